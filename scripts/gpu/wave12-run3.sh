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
