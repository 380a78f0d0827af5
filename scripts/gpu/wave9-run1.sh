#!/bin/bash
# One call (#13): the megakernel's live state. base (97cbc78, the kernels of HEAD
# 71180b4) against cold (the seldom-read path state kept in its PATH_STATES slot, not
# in registers) and both (cold, plus each vertex's shadow ray traced after its BSDF
# sample, when the surface is dead). bench in two alternating rounds (kernel stats in
# the first), then Table 1 with each. Binaries: .gpu/binz/{base,cold,both}.gz.
#   bash scripts/gpu/wave9-run1.sh     carry: .gl, .gpu
# Its steps now come from common.sh; the commands they run are the call's. Only the
# printed summary's Table 1 columns differ from the output kept in docs/results.
W=/tmp/w1; BINS=${BINS:-"base cold both"}; BENCH_ROUND2=""
. scripts/gpu/common.sh
gpu_setup
gpu_bench_rounds
gpu_table1
gpu_summary
