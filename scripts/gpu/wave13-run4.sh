#!/bin/bash
# One call (#13, session 20) after wave13-run3: the traversal loop with at most K
# triangle tests a pass, a lane with triangles left skipping the pass's node visit
# (PATHREGEN_GLSL_DEFINES=BVH_TRIANGLE_BLOCK=K, K = 1, 2, 4; each lane's tests and visits
# keep their order, so hits are the same bit for bit). bench of head and the three in
# two alternating rounds, then the cycle profile's sections of PR on Sibenik and the
# Cornell box with each. Binaries built here (at 3439976, which has the experiment):
#   cargo build --release && gzip -c target/release/pathregen > .gpu/binz/head.gz
#   PATHREGEN_GLSL_DEFINES=BVH_TRIANGLE_BLOCK=1 cargo build --release  -> tb1.gz (2, 4 alike)
#   bash scripts/gpu/wave13-run4.sh     carry: .gl, .gpu
W=/tmp/w13d; BINS="head tb1 tb2 tb4"
. scripts/gpu/common.sh
gpu_setup
ROUNDS=2 gpu_bench_rounds
for b in $BINS; do for scene in cornell-box sibenik; do
  timeout 60 $W/$b profile $scene --shared $S --mode pr --cycles --no-overhead --width 512 --height 512 --spp 16 --json $R/cycles-$b-$scene.json > $R/cycles-$b-$scene.txt 2>&1
  echo "cycles $b $scene rc $?" >> $OUT/ab.txt
done; done
gpu_pack
for f in $R/cycles-*.txt; do echo "=== $(basename $f .txt)"; grep -E "utilization|^\| regeneration" $f; done > $OUT/cycles.txt
gpu_summary 2>/dev/null | grep -v "^=== table1" > $OUT/summary.txt
cat $OUT/cycles.txt; grep -E "^(head|tb[124]) r[12] \| [a-z-]+ \| [0-9]" $OUT/summary.txt; grep -E "refill .*random" $OUT/summary.txt; grep rc $OUT/ab.txt | tr '\n' ' '
