#!/bin/bash
# One call (#13): what lands (final: the megakernel's live state cut, the BVH preset by
# scene size) against base (97cbc78, the kernels of 71180b4), and fold (final with
# PATHREGEN_GLSL_DEFINES=FOLD_COUNTS: each bounce's ray and path counts summed over the
# subgroup at once, not carried per lane). bench in two alternating
# rounds (kernel stats in the first, refilling lanes in the second), Table 1 with each,
# then final's scaling scenes: 200k triangles with slow and very-slow, and 1M / 10M with
# the default. Binaries: .gpu/binz/{base,final,fold}.gz.
#   bash scripts/gpu/wave9-run3.sh     carry: .gl, .gpu
W=/tmp/w3; BINS="base final fold"
. scripts/gpu/common.sh
gpu_setup
gpu_bench_rounds
gpu_table1
for q in slow very-slow; do
  timeout 60 $W/final bench --scaling 2e5 --time 0.5 --bvh-build $q --json $R/scaling-2e5-$q.json > $R/scaling-2e5-$q.md 2>&1
  echo "scaling 2e5 $q rc $?" >> $OUT/ab.txt; grep -E "^\| [0-9]" $R/scaling-2e5-$q.md | sed "s/^/$q /" >> $OUT/ab.txt
done
timeout 150 $W/final bench --scaling 1e6,1e7 --time 0.5 --json $R/scaling-auto.json > $R/scaling-auto.md 2>&1
echo "scaling auto rc $?" >> $OUT/ab.txt; grep -E "^\| [0-9]" $R/scaling-auto.md | sed "s/^/auto /" >> $OUT/ab.txt
gpu_pack
gpu_summary
