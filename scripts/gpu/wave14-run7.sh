#!/bin/bash
# One call (#13, session 21): final2 (3d9fdb8) against final3 (bvh_step over in the step
# whose node visit leaves nothing, rather than one step later), refilling lanes' rays on
# the three shared scenes, two alternating rounds.
#   cargo build --release  -> final3.gz;  bash scripts/gpu/wave14-run7.sh   carry: .gl, .gpu
W=/tmp/w14g; BINS="final2 final3"
. scripts/gpu/common.sh
gpu_setup
for r in 1 2; do for b in $BINS; do
  timeout 60 $W/$b bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 --persistent-lanes 135168 --json $R/refill-$b-$r.json > $R/refill-$b-$r.md 2>&1
  echo "refill $b $r rc $?" >> $OUT/ab.txt
  grep -E "^\| [a-z-]+ \| (primary|diffuse|random) \|" $R/refill-$b-$r.md | sed "s/^/$b r$r /" >> $OUT/refill.txt
done; done
gpu_pack
cat $OUT/refill.txt | cut -c1-120; grep rc $OUT/ab.txt | tr '\n' ' '
