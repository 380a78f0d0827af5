#!/bin/bash
# One call (#13, session 11): the commit that adopts the near/far word decode and the
# refilling trace_rays ("final", trace_bvh on local variables) against the binary of
# before ("base"), then Table 1 with it.
#   bash scripts/gpu/wave7-run3.sh     carry: .gl, .gpu (binaries in .gpu/binz)
BINS="base final" bash scripts/gpu/wave7-run2.sh
S=$PWD/.gpu; W=/tmp/w
timeout 200 $W/final table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --markdown $OUT/table1.md > $W/table1.out 2>&1; echo "table1 rc $?"
echo "=== table1"; cut -c1-300 $OUT/table1.md
