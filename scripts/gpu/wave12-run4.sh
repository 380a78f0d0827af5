#!/bin/bash
# One call (#13) after wave12-run3, where cold and defer gained 1-2% on Sibenik and
# Sponza but lost 2-4% on the Cornell box, whose eye kernel kept its 127-128 registers
# while paying the per-bounce fold. eyehead: defer's light kernel (f1e711e) with head's
# eye kernel (f5c1262's glsl/bdpt_trace_eye_paths.comp), built in the working tree:
#   git show f5c1262:glsl/bdpt_trace_eye_paths.comp > glsl/bdpt_trace_eye_paths.comp
#   cargo build --release && gzip -c target/release/pathregen > .gpu/binz/eyehead.gz
# against head and defer (wave12-run3's binaries): Table 1 of BDPT, two alternating rounds.
#   bash scripts/gpu/wave12-run4.sh     carry: .gl, .gpu
W=/tmp/w12d; BINS="head defer eyehead"
. scripts/gpu/common.sh
gpu_setup
gpu_bdpt_table1_rounds
cat $OUT/ab.txt | tr '\n' ' '; echo; cat $OUT/bdpt.txt
