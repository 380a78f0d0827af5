#!/bin/bash
# One short call (#13) after wave11-run2: the default BDPT PR lanes (135 168, 5616e9c)
# as run, in Table 1 of BDPT, and a one-off render of the built-in scene. Binary built
# here at a266de9:
#   cargo build --release && gzip -c target/release/pathregen > .gpu/binz/final.gz
#   bash scripts/gpu/wave11-run3.sh     carry: .gl, .gpu
W=/tmp/w11c; BINS="final"
. scripts/gpu/common.sh
gpu_setup
timeout 150 $W/final table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --integrator bdpt --markdown $R/table1-bdpt-final.md > $R/table1-bdpt-final.out 2>&1
echo "table1 bdpt final rc $?" >> $OUT/ab.txt
(cd $R && timeout 60 $W/final render --width 512 --height 512 --spp 64 -o render.exr > render.out 2>&1; echo "render rc $?" >> $OUT/ab.txt)
gpu_pack
echo "=== final: scene | variant | lm | PR | PR util | PR ms/spp" > $OUT/bdpt.txt
grep -E "^\| (cornell|sib|spo)" $R/table1-bdpt-final.md | cut -d'|' -f2,3,7,9,12,15 >> $OUT/bdpt.txt
cat $OUT/ab.txt $OUT/bdpt.txt; tail -4 $R/render.out
