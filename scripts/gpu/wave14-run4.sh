#!/bin/bash
# One call (#13, session 21) after wave14-run3: final (the if-if pass) with refilling
# lanes that refill once a quarter of a subgroup is idle (its default) against once an
# eighth (r4) and three eighths (r12) are (PATHREGEN_GLSL_DEFINES=REFILL_AT_32NDS=4 /
# 12), on the refilling lanes' rays, two alternating rounds; then final's Table 1 and its
# cycle profile of PR on the three shared scenes. Binaries built here:
#   cargo build --release  -> final.gz;  PATHREGEN_GLSL_DEFINES=REFILL_AT_32NDS=4 ... -> r4.gz
#   bash scripts/gpu/wave14-run4.sh     carry: .gl, .gpu
W=/tmp/w14d; BINS="final r4 r12"
. scripts/gpu/common.sh
gpu_setup
for r in 1 2; do for b in $BINS; do
  timeout 60 $W/$b bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 --persistent-lanes 135168 --json $R/refill-$b-$r.json > $R/refill-$b-$r.md 2>&1
  echo "refill $b $r rc $?" >> $OUT/ab.txt
  grep -E "^\| [a-z-]+ \| (primary|diffuse|random) \|" $R/refill-$b-$r.md | sed "s/^/$b r$r /" >> $OUT/refill.txt
done; done
gpu_pack
BINS=final gpu_table1 >> $OUT/ab.txt
for scene in cornell-box sibenik sponza-dabrovic; do
  timeout 60 $W/final profile $scene --shared $S --mode pr --cycles --width 512 --height 512 --spp 16 --json $R/cycles-final-$scene.json > $R/cycles-final-$scene.txt 2>&1
  echo "cycles $scene rc $?" >> $OUT/ab.txt
done
gpu_pack
for f in $R/cycles-*.txt; do echo "=== $(basename $f .txt)"; grep -E "utilization|^\| (regeneration|closing)" $f; done > $OUT/cycles.txt
BINS=final gpu_summary 2>/dev/null | grep "^=== table1" -A9 > $OUT/table1.txt
cat $OUT/table1.txt $OUT/cycles.txt | cut -c1-170; grep random $OUT/refill.txt; grep rc $OUT/ab.txt | tr '\n' ' '
