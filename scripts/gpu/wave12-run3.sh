#!/bin/bash
# One call (#13) after wave12-run2, which read BDPT's kernels at 121-128 registers
# (the path tracer's: 80). Three binaries, built here one after another:
#   head:  f5c1262;
#   cold:  c7c219d (BDPT's eye and light kernels keep only what a bounce reads in
#          registers, and fold their counts per bounce);
#   defer: f1e711e (cold, and the light kernel's camera connection traced after the
#          vertex's BSDF sample);
#   each: cargo build --release && gzip -c target/release/pathregen > .gpu/binz/NAME.gz
#   bash scripts/gpu/wave12-run3.sh     carry: .gl, .gpu
# First each binary's kernel statistics (a short bench), then Table 1 of BDPT with
# each, in two alternating rounds. Images are those of head, bit for bit, on lavapipe.
W=/tmp/w12c; BINS="head cold defer"
. scripts/gpu/common.sh
gpu_setup
gpu_bdpt_kernel_stats
gpu_bdpt_table1_rounds
cat $OUT/ab.txt | tr '\n' ' '; echo; grep -E "cornell|sibenik" $OUT/regs.txt | cut -c1-120; cat $OUT/bdpt.txt
