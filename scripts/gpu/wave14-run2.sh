#!/bin/bash
# One call (#13, session 21) after wave14-run1: the fused pass's capacity. fused (two
# triangle slots, one test a pass) against fused3 (three slots) and fusedt2 (two tests a
# pass). bench in two alternating rounds (round 2 with refilling lanes). Binaries built
# here (at this script's commit):
#   PATHREGEN_GLSL_DEFINES=BVH_FUSED_PASS cargo build --release  -> fused.gz
#   PATHREGEN_GLSL_DEFINES=BVH_FUSED_PASS,BVH_FUSED_SLOTS=3 ...   -> fused3.gz
#   PATHREGEN_GLSL_DEFINES=BVH_FUSED_PASS,BVH_FUSED_TESTS=2 ...   -> fusedt2.gz
#   bash scripts/gpu/wave14-run2.sh     carry: .gl, .gpu
W=/tmp/w14b; BINS=${BINS:-"fused fused3 fusedt2"}
. scripts/gpu/common.sh
gpu_setup
ROUNDS=2 gpu_bench_rounds
gpu_summary 2>/dev/null | grep -v "^=== table1" > $OUT/summary.txt
grep -E "^[a-z0-9]+ r[12] \| [a-z-]+ \| [0-9]" $OUT/summary.txt; grep -E "refill .*random" $OUT/summary.txt; grep -E "regenerate_paths" $OUT/kernel-stats.txt | cut -c1-120; grep rc $OUT/ab.txt | tr '\n' ' '
