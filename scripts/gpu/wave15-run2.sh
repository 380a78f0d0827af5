#!/bin/bash
# One call (#13, session 23), best on an H100. head (4fd22bc) against pre (d3717a9: the
# if-if pass as a specialization constant, before the closing phase could compact: does
# the compactable kernel cost anything when off?) and rstr (head with
# PATHREGEN_GLSL_DEFINES=SCENE_RESTRICT: the scene arrays `readonly restrict`). bench in
# two alternating rounds (kernel statistics, then refilling lanes: the random-ray goal);
# head's Table 1; head's generated lattices of 1e6 and 1e7 triangles (goal 4). Binaries
# built here:
#   git checkout d3717a9 -- glsl src build.rs && cargo build --release -> pre.gz
#   git checkout HEAD -- glsl src build.rs && cargo build --release   -> head.gz
#   at be0473d: PATHREGEN_GLSL_DEFINES=SCENE_RESTRICT cargo build --release -> rstr.gz
#   (the define was removed after this run: docs/results/gpu/h200-wave15)
#   carry: .gl, .gpu
W=/tmp/w15b; BINS="head pre rstr"
. scripts/gpu/common.sh
gpu_setup
ROUNDS=2 gpu_bench_rounds
timeout 100 $W/head table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --markdown $R/table1-head.md --json $R/table1-head.json > $R/table1-head.out 2>&1
echo "table1 head rc $?" >> $OUT/ab.txt
gpu_pack
timeout 120 $W/head bench --scaling 1e6,1e7 --time 0.5 --json $R/scaling-head.json > $R/scaling-head.md 2>&1
echo "scaling head rc $?" >> $OUT/ab.txt
grep -E "^\| [0-9]" $R/scaling-head.md | sed "s/^/head /" >> $OUT/scaling.txt
gpu_pack
BINS=head gpu_summary > $OUT/summary-table1.txt 2>&1
gpu_summary 2>/dev/null | grep -v "^=== table1" > $OUT/summary.txt
cat $OUT/summary-table1.txt | head -11; grep -E "^[a-z0-9-]+ r[12] \| [a-z-]+ \| [0-9]" $OUT/summary.txt; grep -E "refill .*random" $OUT/summary.txt
cat $OUT/scaling.txt | cut -c1-170; grep rc $OUT/ab.txt | tr '\n' ' '
