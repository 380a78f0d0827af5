#!/bin/bash
# One call (#13, session 21): head (the "while-while" traversal loop, 2cd5e99's default)
# against final (the fused "if-if" pass as the only loop). bench in two alternating
# rounds (round 2 with refilling lanes); final with leaves of at most 2 triangles;
# McGuire's Cornell box; the generated lattices of 1e5 to 1e7 triangles (bench
# --scaling), each binary. Binaries built here:
#   git checkout 2cd5e99 && cargo build --release  -> head.gz (the experiment off)
#   cargo build --release (at this script's commit)  -> final.gz
#   bash scripts/gpu/wave14-run3.sh     carry: .gl, .gpu
W=/tmp/w14c; BINS="head final"
. scripts/gpu/common.sh
gpu_setup
ROUNDS=2 gpu_bench_rounds
timeout 60 $W/final bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 --bvh-leaf-triangles 2 --json $R/bench-final-leaf2.json > $R/bench-final-leaf2.md 2>&1
echo "final leaf2 rc $?" >> $OUT/ab.txt
grep -E "^\| (cornell|sibenik|sponza)" $R/bench-final-leaf2.md | sed "s/^/final-leaf2 r1 /" >> $OUT/ab.txt
for b in $BINS; do
  timeout 40 $W/$b bench --shared $S --scenes cornell-box-mcguire --time 0.5 --json $R/mcguire-$b.json > $R/mcguire-$b.md 2>&1
  echo "mcguire $b rc $?" >> $OUT/ab.txt
  grep -E "^\| cornell" $R/mcguire-$b.md | sed "s/^/$b r1 /" >> $OUT/ab.txt
done
gpu_pack
for b in $BINS; do
  timeout 120 $W/$b bench --scaling 1e5,1e6,1e7 --time 0.5 --json $R/scaling-$b.json > $R/scaling-$b.md 2>&1
  echo "scaling $b rc $?" >> $OUT/ab.txt
  grep -E "^\| [0-9]" $R/scaling-$b.md | sed "s/^/$b /" >> $OUT/scaling.txt
  gpu_pack
done
gpu_summary 2>/dev/null | grep -v "^=== table1" > $OUT/summary.txt
grep -E "^[a-z0-9-]+ r[12] \| [a-z-]+ \| [0-9]" $OUT/summary.txt; grep -E "refill .*random" $OUT/summary.txt
head -3 $R/scaling-head.md | tail -2; cat $OUT/scaling.txt | cut -c1-170; grep rc $OUT/ab.txt | tr '\n' ' '
