#!/bin/bash
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
B=$PWD/target/release/pathregen
R=/tmp/r; mkdir -p $R
if ! $B devices > $R/devices.txt 2>&1; then export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json; $B devices > $R/devices.txt 2>&1; fi
cat $R/devices.txt
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv > $R/nvidia-smi.txt 2>&1
cd $R
S=/work-shared; S=$OLDPWD/.gpu
SIB="$S/scenes/sibenik/sibenik-lit.gltf --camera-pos=-17,-11,0 --camera-target=10,-9,0 --fov 70"
( time $B bench --shared $S --json bench.json > bench.md 2> bench.err ) 2> bench.time
( time $B table1 --shared $S --json table1.json --markdown table1.md > /dev/null 2> table1.err ) 2> table1.time
for m in no pr; do $B profile $SIB --mode $m --width 512 --height 512 --spp 4 --json profile-sibenik-$m.json > profile-sibenik-$m.txt 2>&1; done
for m in no pr; do $B profile --mode $m --width 512 --height 512 --spp 4 --json profile-cornell-$m.json > profile-cornell-$m.txt 2>&1; done
( time $B render --width 512 --height 512 --spp 256 -o cornell-512.exr > cornell-render.txt 2>&1 ) 2>> cornell-render.txt
$B render $SIB --width 512 --height 512 --spp 64 -o sibenik-512.exr > sibenik-render.txt 2>&1
tar czf $OUT/results.tgz -C /tmp r
cat bench.md; cat table1.md | head -20; cat profile-*.txt | grep util; tail -3 cornell-render.txt
