#!/bin/bash
# One call (#13, session 10): persistent threads with dynamic ray fetch (Aila and Laine
# 2009; `bench --persistent-lanes`) against one lane per ray, measured warm for the
# first time, at four lane counts (132 SMs x 512, x 1024, x 2048 lanes, and 2^20).
#   bash scripts/gpu/wave6-run6.sh     carry: .gl, .gpu, target/release/pathregen
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; B=$PWD/target/release/pathregen; mkdir -p /tmp/w
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
$B devices 2>&1 | head -1
for L in 67584 135168 270336 1048576; do
  timeout 150 $B bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.1 --spp 4 --persistent-lanes $L --json /tmp/w/p$L.json > /tmp/w/p$L.md 2> /tmp/w/p$L.err
  grep -E '^\| (cornell|sib|spo)' /tmp/w/p$L.md | grep -E "primary|diffuse|random" | sed "s|^|$L |" >> $OUT/persistent.txt
done
cd /tmp/w && tar czf $OUT/wave6-run6.tar.gz *
echo "=== (lanes | scene | rays | one lane per ray | persistent | ratio | hit or miss differs | other triangle)"; cat $OUT/persistent.txt
