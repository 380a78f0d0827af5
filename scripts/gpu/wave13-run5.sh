#!/bin/bash
# One call (#13, session 20) after wave13-run4, where one triangle test a pass (tb1) gave
# Sibenik's and Sponza's PR +3-4% and took 9% off the Cornell box's: head and tb1 on the
# generated lattices of 1e3 to 1e6 triangles (bench --scaling) and on McGuire's Cornell
# box, in alternating order, to see where the one turns into the other. Binaries as
# wave13-run4's (head.gz, tb1.gz).
#   bash scripts/gpu/wave13-run5.sh     carry: .gl, .gpu
W=/tmp/w13e; BINS="head tb1"
. scripts/gpu/common.sh
gpu_setup
for b in head tb1; do
  timeout 80 $W/$b bench --scaling 1e3,1e4,1e5,1e6 --time 0.5 --json $R/scaling-$b.json > $R/scaling-$b.md 2>&1
  echo "scaling $b rc $?" >> $OUT/ab.txt
  grep -E "^\| [0-9]" $R/scaling-$b.md | sed "s/^/$b /" >> $OUT/ab.txt
  timeout 40 $W/$b bench --shared $S --scenes cornell-box-mcguire --time 0.5 --json $R/mcguire-$b.json > $R/mcguire-$b.md 2>&1
  echo "mcguire $b rc $?" >> $OUT/ab.txt
  grep -E "^\| cornell" $R/mcguire-$b.md | sed "s/^/$b /" >> $OUT/ab.txt
  gpu_pack
done
head -3 $R/scaling-head.md | tail -1; grep -E "^\| (triangles|scene)" $R/scaling-head.md $R/mcguire-head.md | head -2
cat $OUT/ab.txt
