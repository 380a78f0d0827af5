#!/bin/bash
# One call (#13): the megakernel's experimental schedules against the default, Table 1
# and study with each. Build the binaries with scripts/gpu/wave8-build.sh, which puts
# each gzipped in .gpu/binz/NAME.gz:
#   old      c9a0d55, before trace_pair (does trace_bvh as trace_pair's one-ray case cost?)
#   base     HEAD, default build
#   pair     HEAD, PATHREGEN_GLSL_DEFINES=PAIRED_SHADOW_RAYS
#   refill4  HEAD, PATHREGEN_GLSL_DEFINES=MEGAKERNEL_REFILL=4 (shade once half waits)
#   refill8  HEAD, PATHREGEN_GLSL_DEFINES=MEGAKERNEL_REFILL=8 (once all wait)
# About 85 s a binary and round on an H100 (bench 0.5 s a mode, then Table 1), then
# study (~10 s a binary). Few files come back from a call, so everything but the
# summaries is in $OUT/results.tar.gz.
#   bash scripts/gpu/wave8-run1.sh     carry: .gl, .gpu
# Its steps now come from common.sh; the commands they run are the call's. Only the
# printed summary's Table 1 columns differ from the output kept in docs/results.
W=/tmp/w; BINS=${BINS:-old base pair refill4 refill8}
ROUNDS=${ROUNDS:-1}; BENCH_ROUND2=""; BENCH_TIMEOUT=150; TABLE1_TIMEOUT=150
. scripts/gpu/common.sh
gpu_setup
gpu_bench_rounds
[ -z "$NOTABLE" ] && gpu_table1
# The BVH builder's quality: base again with bench --bvh-build slow (HEAD has the flag;
# base's own bench above is the medium build).
if $W/base bench --help 2>/dev/null | grep -q bvh-build && [ -z "$NOBVH" ]; then
  timeout 100 $W/base bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 --bvh-build slow --json $R/bench-bvh-slow.json > $R/bench-bvh-slow.md 2>&1
  echo "bvh-slow 1 rc $?" >> $OUT/ab.txt
  grep -E "^\| (cornell|sibenik|sponza)" $R/bench-bvh-slow.md | sed "s/^/bvh-slow r1 /" >> $OUT/ab.txt
  gpu_pack
fi
# study (Cornell box against its 16k-spp reference): NO, PR and the wavefront with the
# default binary, PR with each other one.
[ -z "$NOSTUDY" ] && for b in $BINS; do
  set_="--setting pr"; [ $b = base ] && set_="--setting no --setting pr --setting wavefront"
  mkdir -p $R/study-$b
  timeout 100 $W/$b study $S/scenes/cornell-box/cornell-box.gltf --reference $S/reference/cornell-box/cornell-box-16k.exr $set_ --min-time 0.1 --max-time 1.6 --json $R/study-$b/study.json > $R/study-$b.out 2>&1
  echo "study $b rc $?"
done
gpu_pack
gpu_summary
for b in $BINS; do grep -E "^\| (no|pr|wavefront)" $R/study-$b.out 2>/dev/null | sed "s/^/study $b /" | cut -c1-150; done
