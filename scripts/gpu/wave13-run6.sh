#!/bin/bash
# One call (#13, session 20), last: Table 1 (NO, PR and the wavefront on the three
# shared scenes and their darker and brighter variants) with the binary of wave13-run4's
# head (.gpu/binz/head.gz, 3439976 without the define: the production kernels of
# d8e1de7 and after), for the regeneration dispatch's utilization goal.
#   bash scripts/gpu/wave13-run6.sh     carry: .gl, .gpu
W=/tmp/w13f; BINS="head"
. scripts/gpu/common.sh
gpu_setup
TABLE1_TIMEOUT=150 gpu_table1 >> $OUT/ab.txt
gpu_summary 2>/dev/null | grep -A12 "^=== table1" > $OUT/summary.txt
cat $OUT/ab.txt $OUT/summary.txt
