#!/bin/bash
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
B=$PWD/target/release/pathregen; S=$PWD/.gpu
R=/tmp/r2; mkdir -p $R; cd $R
$B devices > devices.txt 2>&1; cat devices.txt
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv > nvidia-smi.txt 2>&1
$B bench --shared $S --json bench.json > bench.md 2> bench.err
$B table1 --shared $S --json table1.json --markdown table1.md > /dev/null 2> table1.err
$B table1 --shared $S --regen-camera --json table1-regen-camera.json --markdown table1-regen-camera.md > /dev/null 2> table1b.err
for tr in 30 300; do $B table1 --shared $S --tr $tr --scenes sibenik,sponza-dabrovic --json table1-tr$tr.json --markdown table1-tr$tr.md > /dev/null 2>&1; done
SIB="$S/scenes/sibenik/sibenik-lit.gltf --camera-pos=-17,-11,0 --camera-target=10,-9,0 --fov 70"
for m in no pr; do $B profile $SIB --mode $m --width 512 --height 512 --spp 4 --json profile-sibenik-$m.json > profile-sibenik-$m.txt 2>&1; $B profile --mode $m --width 512 --height 512 --spp 4 --json profile-cornell-$m.json > profile-cornell-$m.txt 2>&1; done
for m in "no" "pr" "pr --regen-camera"; do t=$(echo $m | tr -d ' -'); $B render --mode $m --time 5 --spp 100000000 --width 256 --height 256 -o et-$t.exr --no-png > et-$t.txt 2>&1; $B compare et-$t.exr $S/reference/cornell-box/cornell-box-16k.exr >> et-$t.txt; done
rm -f et-*.exr
tar czf $OUT/results2.tgz -C /tmp r2
cat bench.md; grep "^|" table1.md; grep "^|" table1-regen-camera.md; for tr in 30 300; do echo tr $tr; grep "scene |" table1-tr$tr.md; done; grep util profile-*.txt; for f in et-*.txt; do echo $f; grep -E "passes|Mrays|longest|bias|rmse" $f; done
