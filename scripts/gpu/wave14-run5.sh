#!/bin/bash
# One call (#13, session 21) after wave14-run4, whose cycle profile of final on Sibenik
# and Sponza summed to more than the dispatch (shares of -42% "other"), and counted node
# steps in a pipeline that does not count them: head and final, profile --cycles of PR
# on the three shared scenes in two alternating rounds, to see whether head's profile
# does it too. Binaries as wave14-run3's (head.gz, final.gz).
#   bash scripts/gpu/wave14-run5.sh     carry: .gl, .gpu
W=/tmp/w14e; BINS="head final"
. scripts/gpu/common.sh
gpu_setup
for r in 1 2; do for b in $BINS; do for scene in cornell-box sibenik sponza-dabrovic; do
  timeout 60 $W/$b profile $scene --shared $S --mode pr --cycles --width 512 --height 512 --spp 16 --json $R/cycles-$b-$scene-$r.json > $R/cycles-$b-$scene-$r.txt 2>&1
  echo "cycles $b $scene $r rc $?" >> $OUT/ab.txt
done; done; done
gpu_pack
for f in $R/cycles-*.txt; do echo "=== $(basename $f .txt)"; grep -E "utilization|^\| (regeneration|closing)" $f; done > $OUT/cycles.txt
cat $OUT/cycles.txt | cut -c1-150; grep rc $OUT/ab.txt | tr '\n' ' '
