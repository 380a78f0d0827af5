#!/bin/bash
# One call (#13), after wave10-run3 (docs/results/gpu/h200-wave10): measures edbf798,
# where a renderer keeps the resident lanes its first FirstBatch session measured, so that
# bench's measured render (after its warm-up on the same renderer) has no short first
# batch. Against wave2 (3eede36, FirstBatch measured in every render), in two alternating
# rounds of bench (the three shared scenes, 0.5 s warm-up, kernel statistics in round 1),
# then Table 1 with each.
# Binaries, built here (not committed):
#   for c in 3eede36:wave2 edbf798:keep; do git worktree add /tmp/b-${c#*:} ${c%:*} &&
#     (cd /tmp/b-${c#*:} && cargo build --release) &&
#     gzip -c /tmp/b-${c#*:}/target/release/pathregen > .gpu/binz/${c#*:}.gz; done
#   bash scripts/gpu/wave11-run1.sh     carry: .gl, .gpu
# Expected, if the cache works as on lavapipe: keep's PR as run 3's --lanes 101376 row
# (Cornell box 4-5% over 2^18 lanes, wave2 1.5%); "lane_cap" and "resident_lanes" in both
# JSONs 101 376 on an H100 or H200.
# Then BDPT's Table 1 (bdpt-no against bdpt) in two alternating rounds: keep against lvb
# (keep plus the light vertices' share of GPU memory, src/render/bdpt.rs: 1 GiB before,
# at most 4 GiB now), built in the working tree:
#   cargo build --release && gzip -c target/release/pathregen > .gpu/binz/lvb.gz
W=/tmp/w11; BINS="wave2 keep lvb"
. scripts/gpu/common.sh
gpu_setup
BINS="wave2 keep"
BENCH_ROUND2="" gpu_bench_rounds
gpu_table1 >> $OUT/ab.txt
for r in 1 2; do for b in keep lvb; do
  timeout 150 $W/$b table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --integrator bdpt --markdown $R/table1-bdpt-$b-$r.md > $R/table1-bdpt-$b-$r.out 2>&1
  echo "table1 bdpt $b $r rc $?" >> $OUT/ab.txt
done; gpu_pack; done
for b in $BINS; do echo "$b: $(grep -h '"lane_cap"\|"resident_lanes"' $R/bench-$b-2.json | tr -d ' \n')"; done > $OUT/lanes.txt
gpu_summary > $OUT/summary.txt
for f in $R/table1-bdpt-*.md; do echo "=== $(basename $f .md): scene | variant | lm | NO | PR | PR util | NO ms/spp | PR ms/spp"; grep -E "^\| (cornell|sib|spo)" $f | cut -d'|' -f2,3,7,8,9,12,14,15; done > $OUT/bdpt.txt
cat $OUT/lanes.txt $OUT/summary.txt $OUT/bdpt.txt
