#!/bin/bash
# One short call (#13, session 23), for an H100: goal 1 (Sibenik random rays >= 4 000
# with refilling lanes) with the committed traversal, which has run on H200s only. One
# bench of head (4fd22bc's kernels, run 2's head.gz) with refilling lanes, twice.
#   carry: .gl, .gpu
W=/tmp/w15c; BINS="head"
. scripts/gpu/common.sh
gpu_setup
for r in 1 2; do
  timeout 80 $W/head bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 --persistent-lanes 135168 --json $R/bench-head-$r.json > $R/bench-head-$r.md 2>&1
  echo "bench head $r rc $?" >> $OUT/ab.txt
done
gpu_pack
for r in 1 2; do grep -E "^\| [a-z-]+ \| random \|" $R/bench-head-$r.md | sed "s/^/r$r /"; grep -E "^\| (cornell|sibenik|sponza)" $R/bench-head-$r.md | cut -d'|' -f2,6,7,8,9,10 | sed "s/^/r$r /"; done
grep rc $OUT/ab.txt | tr '\n' ' '
