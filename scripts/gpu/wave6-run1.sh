#!/bin/bash
# One call (#13, session 10): do later scenes of a bench process run slow because of where
# their buffers' memory lies? The same binary with its device-local buffers suballocated
# from blocks of device memory (PATHREGEN_SUBALLOCATE=1, the pool of src/gpu/memory.rs)
# and with one allocation per buffer (=0, as before), alternating:
# - three rounds of the three shared scenes in bench's order (cornell-box first);
# - the two scene orders of Sibenik and Sponza, and Sibenik alone;
# - a validation-layer render with suballocation;
# with nvidia-smi's clocks and clock-event reasons beside each run (smi.txt).
# Summaries land in $OUT as they come; full outputs in $OUT/wave6-run1.tar.gz at the end.
#   bash scripts/gpu/wave6-run1.sh     carry: .gl, .gpu, target/release/pathregen
# The binary: this commit's parent with docs/results/gpu/h100-wave6/suballocation.patch
# applied (the pool was measured, found not to matter, and left out), without bench's warm-up.
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; B=$PWD/target/release/pathregen; mkdir -p /tmp/w
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
$B devices > $OUT/devices.txt 2>&1; nvidia-smi -L >> $OUT/devices.txt 2>&1; head -3 $OUT/devices.txt
smi() {
  echo "$1: $(nvidia-smi --query-gpu=clocks.sm,clocks.mem,temperature.gpu,power.draw,pstate,utilization.gpu,clocks_event_reasons.active --format=csv,noheader 2>&1 | head -1)" >> $OUT/smi.txt
}
nvidia-smi -q -d PERFORMANCE,CLOCK,POWER > /tmp/w/smi-start.txt 2>&1
# bench NAME SUBALLOCATE SCENES TIME
bench() {
  smi "$1"
  PATHREGEN_SUBALLOCATE=$2 timeout 120 $B bench --shared $S --scenes $3 --time $4 --spp 2 --json /tmp/w/$1.json > /tmp/w/$1.md 2> /tmp/w/$1.err
  grep -E '^\| (cornell|sib|spo)' /tmp/w/$1.md | cut -d'|' -f2,6-10 | tr -s ' ' | sed "s|^|$1 |" >> $OUT/runs.txt
}
all=cornell-box,sibenik,sponza-dabrovic
for r in 1 2 3; do
  bench ab-pool-$r 1 $all 0.3
  bench ab-dedicated-$r 0 $all 0.3
done
for m in 1 0; do
  n=$([ $m = 1 ] && echo pool || echo dedicated)
  bench order-$n-spo-sib $m sponza-dabrovic,sibenik 0.1
  bench order-$n-sib-spo $m sibenik,sponza-dabrovic 0.1
  bench alone-$n-sib $m sibenik 0.1
done
PATHREGEN_VALIDATION=1 timeout 60 $B render --mode pr --width 64 --height 64 --spp 4 -o /tmp/w/val.exr > /tmp/w/validation.txt 2>&1
echo "rc $?" >> /tmp/w/validation.txt; tail -4 /tmp/w/validation.txt > $OUT/validation.txt
nvidia-smi -q -d PERFORMANCE,CLOCK,POWER > /tmp/w/smi-end.txt 2>&1
grep -h "block(s)" /tmp/w/*.err | sort | uniq -c > $OUT/blocks.txt
cd /tmp/w && tar czf $OUT/wave6-run1.tar.gz *
echo "=== validation"; cat $OUT/validation.txt
echo "=== blocks"; cat $OUT/blocks.txt
echo "=== smi"; cat $OUT/smi.txt
echo "=== runs (run | scene | primary | diffuse | random | NO | PR Mrays/s)"; cat $OUT/runs.txt
