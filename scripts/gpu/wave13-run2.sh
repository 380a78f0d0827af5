#!/bin/bash
# One call (#13, session 20) after wave13-run1, whose profile counted traversal steps
# and timed sections in one pipeline (2.7-3x slower than unprofiled): now the sections
# alone (profile --cycles), NO and PR on the three shared scenes; the traversal steps
# alone (--traversal-steps) with head and with triangle postponing at 20% and 50%
# (PATHREGEN_GLSL_DEFINES=BVH_POSTPONE_TRIANGLES=P); bench of the three binaries in two
# alternating rounds. Binaries built here:
#   cargo build --release && gzip -c target/release/pathregen > .gpu/binz/head.gz
#   PATHREGEN_GLSL_DEFINES=BVH_POSTPONE_TRIANGLES=20 cargo build --release  -> post20.gz (50 -> post50.gz)
#   bash scripts/gpu/wave13-run2.sh     carry: .gl, .gpu
W=/tmp/w13b; BINS="head post20 post50"
. scripts/gpu/common.sh
gpu_setup
for scene in cornell-box sibenik sponza-dabrovic; do for mode in pr no; do
  timeout 60 $W/head profile $scene --shared $S --mode $mode --cycles --width 512 --height 512 --spp 16 --json $R/cycles-$scene-$mode.json > $R/cycles-$scene-$mode.txt 2>&1
  echo "cycles $scene $mode rc $?" >> $OUT/ab.txt
done; done
for b in $BINS; do for scene in cornell-box sibenik sponza-dabrovic; do
  timeout 60 $W/$b profile $scene --shared $S --mode pr --traversal-steps --no-overhead --width 512 --height 512 --spp 16 --json $R/steps-$b-$scene.json > $R/steps-$b-$scene.txt 2>&1
  echo "steps $b $scene rc $?" >> $OUT/ab.txt
done; done
gpu_pack
ROUNDS=2 gpu_bench_rounds
gpu_pack
for f in $R/cycles-*.txt $R/steps-*.txt; do echo "=== $(basename $f .txt)"; grep -E "utilization|^\| (regeneration|closing)" $f; done > $OUT/cycles.txt
gpu_summary 2>/dev/null | grep -v "^=== table1" > $OUT/summary.txt
cat $OUT/cycles.txt; grep -E "^(head|post20|post50) r[12] \| [a-z-]+ \| [0-9]" $OUT/summary.txt; grep -E "refill .*random" $OUT/summary.txt
