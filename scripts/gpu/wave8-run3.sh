#!/bin/bash
# One call (#13): the second wave's kernels as they land against c9a0d55 (old):
# new = the megakernels of c9a0d55 again, with the BVH built by BvhBuild::for_triangles.
# bench in two alternating rounds (kernel stats in the first, refilling lanes in the
# second), then Table 1 with each.
# Binaries: .gpu/binz/old.gz, new.gz.
#   bash scripts/gpu/wave8-run3.sh     carry: .gl, .gpu
# Its steps now come from common.sh; the commands they run are the call's. Only the
# printed summary's Table 1 columns differ from the output kept in docs/results.
W=/tmp/w3; BINS="old new"
. scripts/gpu/common.sh
gpu_setup
gpu_bench_rounds
gpu_table1
gpu_summary
