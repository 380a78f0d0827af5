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
for b in $BINS; do
  timeout 60 $W/$b bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --kernel-stats --rays 65536 --repeats 1 --spp 1 --time 0.1 --warm-up 0 > $R/stats-$b.md 2>&1
  echo "stats $b rc $?" >> $OUT/ab.txt
  grep -E "eye_paths|light_paths" $R/stats-$b.md | sed -E "s/, Binary Size [0-9]+, Stack Size 0//; s/^/$b /" >> $OUT/regs.txt
done
gpu_pack
for r in 1 2; do for b in $BINS; do
  timeout 110 $W/$b table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --integrator bdpt --markdown $R/table1-bdpt-$b-$r.md > $R/table1-bdpt-$b-$r.out 2>&1
  echo "table1 bdpt $b $r rc $?" >> $OUT/ab.txt
done; gpu_pack; done
for f in $R/table1-bdpt-*.md; do echo "=== $(basename $f .md): scene | variant | lm | NO | PR | S | PR regen util"; grep -E "^\| (cornell|sib|spo)" $f | cut -d'|' -f2,3,7,8,9,10,13; done > $OUT/bdpt.txt
cat $OUT/ab.txt | tr '\n' ' '; echo; grep -E "cornell|sibenik" $OUT/regs.txt | cut -c1-120; cat $OUT/bdpt.txt
