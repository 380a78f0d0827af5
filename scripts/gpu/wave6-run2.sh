#!/bin/bash
# One call (#13, session 10), after wave6-run1 found that suballocation does not cure the
# slow later scenes: is it the GPU's clock? nvidia-smi logs the SM clock every 20 ms
# (clocks.csv, with each run's start and end in marks.txt) while bench runs:
# - cold (--warm-up 0, as every earlier bench) and warm (the new default, 0.3 s), the
#   three shared scenes in bench's order, alternating;
# - warm, with suballocation on and off (PATHREGEN_SUBALLOCATE), to decide that default;
# - warm, both orders of Sibenik and Sponza, and each alone;
# - warm, the driver-rt peer with kernel statistics (the earlier ratios were cold).
#   bash scripts/gpu/wave6-run2.sh     carry: .gl, .gpu, target/release/pathregen
# The binary: 145994f with bench's first warm-up and docs/results/gpu/h100-wave6/suballocation.patch
# (PATHREGEN_SUBALLOCATE does nothing without it).
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; B=$PWD/target/release/pathregen; mkdir -p /tmp/w
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
$B devices > /tmp/w/devices.txt 2>&1; nvidia-smi -L >> /tmp/w/devices.txt 2>&1; head -3 /tmp/w/devices.txt
nvidia-smi --query-gpu=timestamp,clocks.sm,clocks.mem,power.draw,utilization.gpu --format=csv,noheader -lms 20 > /tmp/w/clocks.csv 2>&1 &
LOG=$!
# bench NAME SUBALLOCATE WARM_UP SCENES TIME [extra args]
bench() {
  local name=$1 m=$2 wu=$3 sc=$4 t=$5; shift 5
  echo "$name start $(date +%Y/%m/%d\ %H:%M:%S.%N)" >> /tmp/w/marks.txt
  PATHREGEN_SUBALLOCATE=$m timeout 150 $B bench --shared $S --scenes $sc --time $t --spp 2 --warm-up $wu "$@" --json /tmp/w/$name.json > /tmp/w/$name.md 2> /tmp/w/$name.err
  echo "$name end $(date +%Y/%m/%d\ %H:%M:%S.%N)" >> /tmp/w/marks.txt
  grep -E '^\| (cornell|sib|spo)' /tmp/w/$name.md | cut -d'|' -f2,6-10 | tr -s ' ' | sed "s|^|$name |" >> $OUT/runs.txt
}
all=cornell-box,sibenik,sponza-dabrovic
bench cold-1 1 0 $all 0.3
bench warm-1 1 0.3 $all 0.3
bench cold-2 1 0 $all 0.3
bench warm-2 1 0.3 $all 0.3
bench warm-dedicated-1 0 0.3 $all 0.3
bench warm-3 1 0.3 $all 0.3
bench warm-dedicated-2 0 0.3 $all 0.3
bench order-spo-sib 1 0.3 sponza-dabrovic,sibenik 0.1
bench order-sib-spo 1 0.3 sibenik,sponza-dabrovic 0.1
bench alone-sib 1 0.3 sibenik 0.1
bench alone-spo 1 0.3 sponza-dabrovic 0.1
bench peer 1 0.3 $all 0.3 --peer driver-rt --kernel-stats
kill $LOG
cp /tmp/w/peer.md $OUT/peer.md; cp /tmp/w/clocks.csv /tmp/w/marks.txt $OUT/
grep -h "notice" /tmp/w/*.err | sort | uniq -c > $OUT/notices.txt
cd /tmp/w && tar czf $OUT/wave6-run2.tar.gz *
echo "=== notices"; head -20 $OUT/notices.txt
echo "=== peer"; grep -E "^\| (cornell|sib|spo)|driver-rt" $OUT/peer.md | cut -c1-240
echo "=== runs (run | scene | primary | diffuse | random | NO | PR Mrays/s)"; cat $OUT/runs.txt
