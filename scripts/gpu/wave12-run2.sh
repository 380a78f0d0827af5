#!/bin/bash
# One call (#13) after wave12-run1: the driver's statistics of every tracing kernel
# (bench --kernel-stats now lists BDPT's eye and light subpaths and the wavefront's
# stages too), then Table 1 of the path tracer and of BDPT, all at one commit on one
# card: where #13's goals stand. Binary built here:
#   cargo build --release && gzip -c target/release/pathregen > .gpu/binz/head.gz
#   bash scripts/gpu/wave12-run2.sh     carry: .gl, .gpu
W=/tmp/w12b; BINS="head"
. scripts/gpu/common.sh
gpu_setup
ROUNDS=1 gpu_bench_rounds
gpu_table1 >> $OUT/ab.txt
timeout 200 $W/head table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --integrator bdpt --markdown $R/table1-bdpt-head.md > $R/table1-bdpt-head.out 2>&1
echo "table1 bdpt head rc $?" >> $OUT/ab.txt
gpu_pack
sed -E "s/, Binary Size [0-9]+, Stack Size 0//" $OUT/kernel-stats.txt | cut -d' ' -f2- > $OUT/regs.txt
gpu_summary > $OUT/summary.txt
echo "=== bdpt: scene | variant | lm | NO | PR | S | PR regen util" >> $OUT/summary.txt
grep -E "^\| (cornell|sib|spo)" $R/table1-bdpt-head.md | cut -d'|' -f2,3,7,8,9,10,13 >> $OUT/summary.txt
grep -E "sibenik" $OUT/regs.txt; cat $OUT/summary.txt
