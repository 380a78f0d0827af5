#!/bin/bash
# One call (#13, session 20): where the path tracer's megakernel cycles go (profile
# --cycles: extension and shadow traversal, shading, the rest; lanes a node visit and a
# triangle test) on the three shared scenes, NO and PR; then bench with tracing
# workgroups of 32, 64 (the default) and 128 invocations, in two alternating rounds.
# (This run's --cycles also counted the traversal steps in the same pipeline: today that
# is --cycles --traversal-steps.) Binaries built here (wg32 and wg128: shared.rs WORKGROUP_SIZE edited, nothing else):
#   cargo build --release && gzip -c target/release/pathregen > .gpu/binz/wg64.gz
#   bash scripts/gpu/wave13-run1.sh     carry: .gl, .gpu
W=/tmp/w13a; BINS="wg64 wg32 wg128"
. scripts/gpu/common.sh
gpu_setup
for scene in cornell-box sibenik sponza-dabrovic; do for mode in pr no; do
  timeout 60 $W/wg64 profile $scene --shared $S --mode $mode --cycles --width 512 --height 512 --spp 16 --json $R/cycles-$scene-$mode.json > $R/cycles-$scene-$mode.txt 2>&1
  echo "cycles $scene $mode rc $?" >> $OUT/ab.txt
done; done
gpu_pack
ROUNDS=2 gpu_bench_rounds
gpu_pack
for f in $R/cycles-*.txt; do echo "=== $(basename $f .txt)"; grep -E "utilization|^\| (regeneration|closing)" $f; done > $OUT/cycles.txt
gpu_summary > $OUT/summary.txt
cat $OUT/cycles.txt; grep -v "^=== table1" $OUT/summary.txt | grep -v "^===.*scene | variant" | head -40
