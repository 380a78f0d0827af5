#!/bin/bash
# One call (#13): the watertight triangle test without dynamic vector indices. glslang
# emits `a[r.kx]` as access chains into function-local vectors, and trace_rays' SPIR-V
# keeps 18 of them (the megakernels' none, after spirv-opt). Two bit-identical variants
# of glsl/bvh.glsl against base (77b838d), in two alternating rounds of bench (kernel
# statistics in round 1, refilling lanes in round 2):
#   sel:  PATHREGEN_GLSL_DEFINES=BVH_TRI_SELECT (components picked by selects);
#   rows: PATHREGEN_GLSL_DEFINES=BVH_TRI_ROWS (sums of products with per-ray rows).
# Binaries, built here in the working tree:
#   gzip -c target/release/pathregen > .gpu/binz/base.gz        # at 77b838d
#   PATHREGEN_GLSL_DEFINES=BVH_TRI_SELECT cargo build --release && gzip -c ... > sel.gz
#   PATHREGEN_GLSL_DEFINES=BVH_TRI_ROWS cargo build --release && gzip -c ... > rows.gz
#   bash scripts/gpu/wave12-run1.sh     carry: .gl, .gpu
W=/tmp/w12; BINS="base sel rows"
. scripts/gpu/common.sh
gpu_setup
gpu_bench_rounds
grep -E "trace_rays|regenerate_paths" $OUT/kernel-stats.txt | grep -E "sibenik" | sed -E 's/, Binary Size [0-9]+, Stack Size 0//' > $OUT/regs.txt
gpu_summary > $OUT/summary.txt
cat $OUT/regs.txt $OUT/summary.txt
