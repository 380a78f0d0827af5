#!/bin/bash
# One call (#13, session 10): how PR's and NO's throughput on the H100 depends on the work
# a bench measures (the PR columns were 4 spp at 512x512: a few milliseconds), warm
# (bench's default warm-up), Cornell box and Sibenik.
#   bash scripts/gpu/wave6-run3.sh     carry: .gl, .gpu, target/release/pathregen
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; B=$PWD/target/release/pathregen; mkdir -p /tmp/w
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
$B devices 2>&1 | head -1
for cfg in "512 4" "512 64" "1024 16" "1024 64" "2048 16"; do
  set -- $cfg
  n=r$1-s$2
  timeout 150 $B bench --shared $S --scenes cornell-box,sibenik --time 0.1 --spp $2 --width $1 --height $1 --rays 8388608 --repeats 3 --json /tmp/w/$n.json > /tmp/w/$n.md 2> /tmp/w/$n.err
  grep -E '^\| (cornell|sib)' /tmp/w/$n.md | cut -d'|' -f2,9-13 | tr -s ' ' | sed "s|^|$n |" >> $OUT/pr-size.txt
done
cd /tmp/w && tar czf $OUT/wave6-run3.tar.gz *
echo "=== (res-spp | scene | NO | PR Mrays/s | PR/NO | NO regen/close ms | PR regen/close ms)"; cat $OUT/pr-size.txt
