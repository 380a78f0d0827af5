#!/bin/bash
# One call (#13), after wave11-run1 (docs/results/gpu/h200-wave11): BDPT's PR lanes. With
# 4 GiB of light vertices a BDPT PR batch has min(2^18, jobs / 4) lanes, so each lane takes
# 6-25 jobs; fewer lanes (down to what the GPU holds at once) take more each and shorten
# the closing phase's share. Table 1 of BDPT with the default and with --lanes 135168,
# 67584, 33792 (whole waves of 1024, 512 and 256 lanes an SM on 132 SMs), the default
# run first and last. --lanes sets bdpt-no's batch too: compare only the PR columns.
# Binary, built here at cb08fa4 (not committed):
#   cargo build --release && gzip -c target/release/pathregen > .gpu/binz/head.gz
#   bash scripts/gpu/wave11-run2.sh     carry: .gl, .gpu
W=/tmp/w11b; BINS="head"
. scripts/gpu/common.sh
gpu_setup
for L in default 135168 67584 33792 default2; do
  case $L in default*) lanes="";; *) lanes="--lanes $L";; esac
  timeout 150 $W/head table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --integrator bdpt $lanes --markdown $R/table1-bdpt-$L.md > $R/table1-bdpt-$L.out 2>&1
  echo "table1 bdpt $L rc $?" >> $OUT/ab.txt
done
gpu_pack
for L in default 135168 67584 33792 default2; do echo "=== $L: scene | variant | lm | PR | PR util | PR ms/spp"; grep -E "^\| (cornell|sib|spo)" $R/table1-bdpt-$L.md | cut -d'|' -f2,3,7,9,12,15; done > $OUT/bdpt.txt
cat $OUT/ab.txt $OUT/bdpt.txt
