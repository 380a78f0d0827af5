#!/bin/bash
# One call (#13, session 22): head (c280b42's kernels, the committed specialization-
# constant pass) against two experiments, bench in two alternating rounds (the second
# with refilling lanes: the random-ray goal on this card); head's bench at Tr 300 and 100
# (the closing phase's share); then head's Table 1 (with the wavefront's stage times) and BDPT's.
#   mant: PATHREGEN_GLSL_DEFINES=BVH_DECODE_MANTISSA (node bytes by the 2^23 trick)
#   shww: PATHREGEN_GLSL_DEFINES=BVH_SHADOW_WHILE_WHILE (any-hit rays test a node's
#         triangles at once; closest-hit rays keep if-if)
#   cargo build --release -> head.gz (and the two variants);  carry: .gl, .gpu
W=/tmp/w15a; BINS="head mant shww"
. scripts/gpu/common.sh
gpu_setup
gpu_bench_rounds
for tr in 300 100; do timeout 100 $W/head bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 --tr $tr --json $R/bench-head-tr$tr.json > $R/bench-head-tr$tr.md 2>&1; echo "bench head tr $tr rc $?" >> $OUT/ab.txt; done
timeout 100 $W/head table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --markdown $R/table1-head.md --json $R/table1-head.json > $R/table1-head.out 2>&1
echo "table1 head rc $?" >> $OUT/ab.txt
timeout 110 $W/head table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --integrator bdpt --markdown $R/table1-bdpt-head.md > $R/table1-bdpt-head.out 2>&1
echo "table1 bdpt head rc $?" >> $OUT/ab.txt
gpu_pack
BINS=head gpu_summary > $OUT/summary.txt 2>&1
grep -E "^\| (cornell|sib|spo)" $R/table1-bdpt-head.md | cut -d'|' -f2,3,7,8,9,10,13 > $OUT/bdpt.txt
BINS="head mant shww"
for b in $BINS; do grep -E "^\| (cornell|sibenik|sponza)" $R/bench-$b-1.md | cut -d'|' -f2,6,7,8,9,10 | sed "s/^/$b r1 /"; grep -E "^\| (cornell|sibenik|sponza)" $R/bench-$b-2.md | cut -d'|' -f2,9,10 | sed "s/^/$b r2 /"; grep -E "^\| [a-z-]+ \| random \|" $R/bench-$b-2.md | cut -c1-90 | sed "s/^/$b refill /"; done
for tr in 300 100; do grep -E "^\| (cornell|sibenik|sponza)" $R/bench-head-tr$tr.md | cut -d'|' -f2,10,12,13 | sed "s/^/head tr$tr /"; done
grep -E "regenerate_paths" $OUT/kernel-stats.txt | sed -E 's/, Binary Size [0-9]+, Stack Size 0.*//' | cut -c1-90
cat $OUT/bdpt.txt; python3 -c "import json;d=json.load(open('$R/table1-head.json'));[print(r['scene'],r['variant'],{k:round(v,2) for k,v in r['wavefront']['stage_ms'].items()}) for r in d['rows'] if r.get('wavefront')]" 2>&1 | cut -c1-200; grep rc $OUT/ab.txt | tr '\n' ' '
