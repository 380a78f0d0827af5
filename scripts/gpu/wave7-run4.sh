#!/bin/bash
# One call (#13, session 11): the twin's open questions and the refill launch size.
# The twin (scripts/gpu/cuda-twin) with launch bounds that cap its registers
# (MIN_BLOCKS), with -use_fast_math, and refilling with a register cap; then the Vulkan
# refilling kernel at three launch sizes. Binary: .gpu/binz/final.gz.
#   bash scripts/gpu/wave7-run4.sh     carry: .gl, .gpu
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; T=$PWD/scripts/gpu/cuda-twin; W=/tmp/w; mkdir -p $W/bin
gzip -dc .gpu/binz/final.gz > $W/final; chmod +x $W/final; B=$W/final
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
$B devices 2>&1 | head -1; nvidia-smi --query-gpu=name,uuid --format=csv,noheader
timeout 200 $B bench --shared $S --scenes sibenik --time 0.2 --export-traversal $W/exp > $OUT/bench-export.md 2>&1; echo "bench rc $?"
V="base: mb16:-DMIN_BLOCKS=16 mb20:-DMIN_BLOCKS=20 mb24:-DMIN_BLOCKS=24 mb32:-DMIN_BLOCKS=32 fast:-use_fast_math wrf8:-DDECODE_WORDS,-DREFILL=8 wrf8mb16:-DDECODE_WORDS,-DREFILL=8,-DMIN_BLOCKS=16 wrf8mb20:-DDECODE_WORDS,-DREFILL=8,-DMIN_BLOCKS=20"
for v in $V; do name=${v%%:*}; flags=$(echo ${v#*:} | tr ',' ' ')
  echo "== $name $flags" >> $OUT/ptxas.txt
  nvcc -O3 -arch=sm_90 -Xptxas -v $flags -o $W/bin/$name $T/traverse.cu >> $OUT/ptxas.txt 2>&1 || echo "$name: build failed" | tee -a $OUT/twin.txt
done
for v in $V; do name=${v%%:*}; [ -x $W/bin/$name ] || continue
  for set in primary diffuse random; do echo "$name $(timeout 60 $W/bin/$name $W/exp/sibenik $set 5 0.3 2>&1)" >> $OUT/twin.txt; done
done
for lanes in 135168 270336 1048576; do
  timeout 120 $B bench --shared $S --scenes sibenik --time 0.2 --persistent-lanes $lanes > $W/lanes-$lanes.md 2>&1
  grep -E "^\| sibenik \| (primary|diffuse|random)" $W/lanes-$lanes.md | sed "s/^/$lanes /" >> $OUT/lanes.txt
done
echo "=== twin (Sibenik)"; sed -E 's|/tmp/w/exp/||; s| rays, | |; s|\(best / median of 5\), ||; s|, [0-9]+ warm-up dispatches||' $OUT/twin.txt | cut -c1-200
echo "=== refilling launch size"; cat $OUT/lanes.txt
