#!/bin/bash
# One call (#13): final (7bded04) against fold2 (final with PATHREGEN_GLSL_DEFINES=
# FOLD_COUNTS, second form: each bounce's counts summed over the subgroup by ballots into
# subgroup-uniform sums; no per-path-end stores but the lane's path count under
# primary-hit reuse). bench in two alternating rounds (kernel stats in the first,
# refilling lanes in the second), then Table 1 with each.
# Binaries: .gpu/binz/{final,fold2}.gz.
#   bash scripts/gpu/wave9-run4.sh     carry: .gl, .gpu
W=/tmp/w4; BINS="final fold2"
. scripts/gpu/common.sh
gpu_setup
gpu_bench_rounds
gpu_table1
gpu_summary
