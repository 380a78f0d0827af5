#!/bin/bash
# One call (#13, session 21) after wave14-run5, where head's and final's cycle profiles
# both summed, once in a while, more vertex cycles than the dispatch had: final2 (final
# with the profile's DROPPED_READINGS counter, sections whose clock went backwards or
# jumped 2^30 cycles, left out) profiles PR on Sibenik four times and Sponza twice.
#   cargo build --release  -> final2.gz;  bash scripts/gpu/wave14-run6.sh   carry: .gl, .gpu
W=/tmp/w14f; BINS="final2"
. scripts/gpu/common.sh
gpu_setup
for r in 1 2 3 4; do for scene in sibenik sponza-dabrovic; do
  [ $scene = sponza-dabrovic ] && [ $r -gt 2 ] && continue
  timeout 60 $W/final2 profile $scene --shared $S --mode pr --cycles --width 512 --height 512 --spp 16 --json $R/cycles-final2-$scene-$r.json > $R/cycles-final2-$scene-$r.txt 2>&1
  echo "cycles $scene $r rc $?" >> $OUT/ab.txt
done; done
gpu_pack
for f in $R/cycles-*.txt; do echo "=== $(basename $f .txt)"; grep -E "utilization|^\| (regeneration|closing)|^note" $f; done > $OUT/cycles.txt
cat $OUT/cycles.txt | cut -c1-150; grep -h -o '"dropped_readings": [0-9]*' $R/*.json | sort | uniq -c; grep rc $OUT/ab.txt | tr '\n' ' '
