#!/bin/bash
# One call (#13, session 11): the CUDA twin of the traversal (scripts/gpu/cuda-twin).
# bench exports its ray sets and hits, then the twin, built here with nvcc in several
# variants, traces the same work; ncu profiles the baseline on Sibenik's diffuse rays.
#   bash scripts/gpu/wave7-run1.sh     carry: .gl, .gpu, target/release/pathregen
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; B=$PWD/target/release/pathregen; T=$PWD/scripts/gpu/cuda-twin; W=/tmp/w; mkdir -p $W/bin
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
$B devices 2>&1 | head -1; nvidia-smi --query-gpu=name,uuid,clocks.max.sm --format=csv,noheader
SCENES=${SCENES:-cornell-box,sibenik,sponza-dabrovic}
timeout 240 $B bench --shared $S --scenes $SCENES --kernel-stats --time 1 --export-traversal $W/exp --json $OUT/bench.json > $OUT/bench.md 2>&1
echo "bench rc $?"
V=${V:-"base:  imprecise:-DIMPRECISE words:-DDECODE_WORDS r40:-maxrregcount=40 r32:-maxrregcount=32 wg128:-DWORKGROUP=128"}
for v in $V; do
  name=${v%%:*}; flags=$(echo ${v#*:} | tr ',' ' ')
  echo "== $name $flags" >> $OUT/ptxas.txt
  nvcc -O3 -arch=sm_90 -Xptxas -v $flags -o $W/bin/$name $T/traverse.cu >> $OUT/ptxas.txt 2>&1 || echo "$name: build failed" | tee -a $OUT/twin.txt
done
for round in $(seq ${ROUNDS:-2}); do for v in $V; do name=${v%%:*}; [ -x $W/bin/$name ] || continue
  for s in ${SCENES//,/ }; do for set in primary diffuse random; do
    [ -f $W/exp/$s/$set.rays ] || continue
    echo "r$round $name $(timeout 60 $W/bin/$name $W/exp/$s $set 5 0.3 2>&1)" >> $OUT/twin.txt
  done; done
done; done
[ -x $W/bin/base ] && cuobjdump -sass $W/bin/base | gzip > $OUT/base.sass.gz
for v in ${NCU:-base}; do [ -x $W/bin/$v ] || continue; echo "== $v" >> $OUT/ncu.txt
  timeout 150 ncu --clock-control none -c 1 --section SpeedOfLight --section Occupancy --section LaunchStats --section WarpStateStats --section SchedulerStats --section InstructionStats --section ComputeWorkloadAnalysis --section MemoryWorkloadAnalysis --section SourceCounters $W/bin/$v $W/exp/sibenik diffuse 1 0 >> $OUT/ncu.txt 2>&1; done
echo "=== bench"; grep -E "^\| (cornell|sibenik|sponza)" $OUT/bench.md | cut -c1-200
echo "=== twin"; sed -E 's|/tmp/w/exp/||; s| rays, | |; s|\(best / median of 5\), ||' $OUT/twin.txt | cut -c1-230
