#!/bin/bash
# One call (#13) after wave12-run4: BDPT's eye kernel, which stayed at 127-128 registers
# because its connections traced while the surface record was live. conn (b99e46e)
# computes the light sample and the connections at the vertex, keeps the connections in a
# per-lane buffer, and traces every shadow ray after the BSDF sample. Against base
# (e9d6abd, run 4's eyehead). Binaries built here:
#   cargo build --release && gzip -c target/release/pathregen > .gpu/binz/NAME.gz
#   bash scripts/gpu/wave12-run5.sh     carry: .gl, .gpu
# Each binary's kernel statistics (a short bench), then Table 1 of BDPT with each, in two
# alternating rounds. Images are base's, bit for bit, on lavapipe.
W=/tmp/w12e; BINS="base conn"
. scripts/gpu/common.sh
gpu_setup
gpu_bdpt_kernel_stats
gpu_bdpt_table1_rounds
cat $OUT/ab.txt | tr '\n' ' '; echo; grep -E "cornell|sibenik" $OUT/regs.txt | cut -c1-120; cat $OUT/bdpt.txt
