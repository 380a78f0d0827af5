#!/bin/bash
# One call (#13), after wave10-run2 (docs/results/gpu/h200-wave10): there the first
# batch on resident lanes only, then batches of that many lanes (--resident-lanes
# first-batch), lost 5% on Sibenik against one wave of every lane (--lanes 101376), as
# resident lanes in every batch did: its first batch, planned for 2^18 lanes, was half
# of the render there. wave2 keeps that first batch short (a job a lane), against base
# (3adbc25, 2^18 lanes) and base --lanes 101376, in two alternating rounds of bench
# (512x512, 64 spp, the three shared scenes), then Table 1 with wave2.
# Binaries: .gpu/binz/{base,wave2}.gz.
#   bash scripts/gpu/wave10-run3.sh     carry: .gl, .gpu
W=/tmp/w10c; BINS="base wave2"
. scripts/gpu/common.sh
gpu_setup
run() {  # $1: binary, $2: tag, then bench flags
  local b=$1 tag=$2; shift 2
  timeout 80 $W/$b bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --rays 1048576 --repeats 2 --time 0.3 "$@" --json $R/bench-$tag.json > $R/bench-$tag.md 2>&1
  echo "$tag rc $?" >> $OUT/ab.txt
  grep -E "^\| (cornell|sibenik|sponza)" $R/bench-$tag.md | cut -d'|' -f2,9,10,11,12,13 | sed "s/^/$tag |/" >> $OUT/ab.txt
}
summary() {
  echo "=== tag | scene | NO | PR | PR/NO | NO regen/close ms | PR regen/close ms"
  grep -v " rc " $OUT/ab.txt
  grep -h '"lane_cap"\|"resident_lanes"' $R/bench-wave2-1.json 2>/dev/null | tr -d ' \n'; echo
  for b in $BINS; do echo "=== table1 $b: scene | variant | NO | PR | PR regen util | WF | WF/PR"; grep -E "^\| (cornell|sib|spo)" $R/table1-$b.md 2>/dev/null | cut -d'|' -f2,3,8,9,13,16,17 | cut -c1-140; done
  grep " rc " $OUT/ab.txt | tr '\n' ' '; echo
}
for r in "base base-1" "wave2 wave2-1 --resident-lanes first-batch" "base L101376-1 --lanes 101376" \
         "base base-2" "wave2 wave2-2 --resident-lanes first-batch" "base L101376-2 --lanes 101376"; do
  run $r; gpu_pack; summary > $OUT/summary.txt
done
timeout 100 $W/wave2 table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --resident-lanes first-batch --markdown $R/table1-wave2.md > $R/table1-wave2.out 2>&1; echo "table1-wave2 rc $?" >> $OUT/ab.txt
gpu_pack; summary > $OUT/summary.txt
cat $OUT/summary.txt
