#!/bin/bash
# One call (#13, session 11): the wavefront's extend and shadow stages as refilling lanes
# ("wfr") against c75fe08 ("final", one lane a queue entry), Table 1 with each, one
# after the other. Binaries: .gpu/binz/final.gz, wfr.gz.
#   bash scripts/gpu/wave7-run5.sh     carry: .gl, .gpu
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; W=/tmp/w; mkdir -p $W
for b in final wfr; do gzip -dc .gpu/binz/$b.gz > $W/$b; chmod +x $W/$b; done
$W/final devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
$W/final devices 2>&1 | head -1; nvidia-smi --query-gpu=name,uuid --format=csv,noheader
for b in final wfr; do
  timeout 150 $W/$b table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --markdown $OUT/table1-$b.md > $W/table1-$b.out 2>&1; echo "$b rc $?"
done
for b in final wfr; do echo "=== $b"; grep -E "^\| (cornell|sib|spo)" $OUT/table1-$b.md | cut -d'|' -f2,3,8,9,16,17,18,19; done
