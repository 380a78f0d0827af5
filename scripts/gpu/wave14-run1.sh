#!/bin/bash
# One call (#13, session 21): the traversal loop's fused pass (PATHREGEN_GLSL_DEFINES=
# BVH_FUSED_PASS): each pass tests at most one triangle and visits at most one node, a
# node's triangles waiting in a second slot while the first still has some. bench of
# head and fused in two alternating rounds (round 2 with refilling lanes), then the
# traversal steps of PR on the three shared scenes with each. Binaries built here:
#   cargo build --release && gzip -c target/release/pathregen > .gpu/binz/head.gz
#   PATHREGEN_GLSL_DEFINES=BVH_FUSED_PASS cargo build --release  -> fused.gz
#   bash scripts/gpu/wave14-run1.sh     carry: .gl, .gpu
W=/tmp/w14a; BINS=${BINS:-"head fused"}
. scripts/gpu/common.sh
gpu_setup
ROUNDS=2 gpu_bench_rounds
for b in $BINS; do for scene in cornell-box sibenik sponza-dabrovic; do
  timeout 60 $W/$b profile $scene --shared $S --mode pr --traversal-steps --no-overhead --width 512 --height 512 --spp 16 --json $R/steps-$b-$scene.json > $R/steps-$b-$scene.txt 2>&1
  echo "steps $b $scene rc $?" >> $OUT/ab.txt
done; done
gpu_pack
for f in $R/steps-*.txt; do echo "=== $(basename $f .txt)"; grep -E "utilization|^\| (regeneration|closing)" $f; done > $OUT/steps.txt
gpu_summary 2>/dev/null | grep -v "^=== table1" > $OUT/summary.txt
cat $OUT/steps.txt | cut -c1-160; grep -E "^[a-z0-9]+ r[12] \| [a-z-]+ \| [0-9]" $OUT/summary.txt; grep -E "refill .*random" $OUT/summary.txt; grep rc $OUT/ab.txt | tr '\n' ' '
