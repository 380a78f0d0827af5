#!/bin/bash
# One call (#13, session 20) after wave13-run2: the cycle profile's sections with
# restarts (§3.1: the pool's atomic and the new camera rays) timed apart from "other",
# NO and PR on the three shared scenes, each profile beside its unprofiled run, and
# PR a second time to see how well the shares repeat. Binary built here:
#   cargo build --release && gzip -c target/release/pathregen > .gpu/binz/head.gz
#   bash scripts/gpu/wave13-run3.sh     carry: .gl, .gpu
W=/tmp/w13c; BINS="head"
. scripts/gpu/common.sh
gpu_setup
for scene in cornell-box sibenik sponza-dabrovic; do for mode in pr no pr; do
  f=cycles-$scene-$mode; [ -e $R/$f.txt ] && f=$f-2
  timeout 60 $W/head profile $scene --shared $S --mode $mode --cycles --width 512 --height 512 --spp 16 --json $R/$f.json > $R/$f.txt 2>&1
  echo "cycles $scene $mode rc $?" >> $OUT/ab.txt
done; done
gpu_pack
for f in $R/cycles-*.txt; do echo "=== $(basename $f .txt)"; grep -E "utilization|^\| (regeneration|closing)" $f; done > $OUT/cycles.txt
cat $OUT/cycles.txt
