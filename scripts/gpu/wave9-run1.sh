#!/bin/bash
# One call (#13): the megakernel's live state. base (97cbc78, the kernels of HEAD
# 71180b4) against cold (the seldom-read path state kept in its PATH_STATES slot, not
# in registers) and both (cold, plus each vertex's shadow ray traced after its BSDF
# sample, when the surface is dead). bench in two alternating rounds (kernel stats in
# the first), then Table 1 with each. Binaries: .gpu/binz/{base,cold,both}.gz.
#   bash scripts/gpu/wave9-run1.sh     carry: .gl, .gpu
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; W=/tmp/w1; R=$W/res; mkdir -p $R
BINS=${BINS:-"base cold both"}
for b in $BINS; do gzip -dc .gpu/binz/$b.gz > $W/$b; chmod +x $W/$b; done
$W/base devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
nvidia-smi --query-gpu=name,uuid --format=csv,noheader | tee $OUT/card.txt
for r in 1 2; do for b in $BINS; do
  ks=""; [ $r = 1 ] && ks="--kernel-stats"
  timeout 100 $W/$b bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 $ks --json $R/bench-$b-$r.json > $R/bench-$b-$r.md 2>&1
  echo "$b $r rc $?" >> $OUT/ab.txt
  grep -E "^\| (cornell|sibenik|sponza)" $R/bench-$b-$r.md | sed "s/^/$b r$r /" >> $OUT/ab.txt
  grep -E "Register Count" $R/bench-$b-$r.md | sed "s/^/$b /" >> $OUT/kernel-stats.txt
done; cd $W && tar czf $OUT/results.tar.gz res; cd - > /dev/null; done
for b in $BINS; do
  timeout 100 $W/$b table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --markdown $R/table1-$b.md > $R/table1-$b.out 2>&1; echo "table1 $b rc $?"
done
cd $W && tar czf $OUT/results.tar.gz res
for b in $BINS; do echo "=== table1 $b: scene | variant | NO | PR | WF (Mrays/s)"; grep -E "^\| (cornell|sib|spo)" $R/table1-$b.md | cut -d'|' -f2,3,8,9,16,17,18,19 | cut -c1-140; done
echo "=== bin round | scene | tris | shading | BVH ms | primary | diffuse | random | NO | PR"
grep -v " rc " $OUT/ab.txt | sed -E 's/\| [a-z +,]*(textures|specular|lambert)[a-z +,]* \|/|/' | cut -d'|' -f1-10 | cut -c1-150
grep rc $OUT/ab.txt | tr '\n' ' '; echo
grep -E "regenerate_paths|close_paths|wavefront_shade|trace_rays" $OUT/kernel-stats.txt | sed -E 's/, Binary Size [0-9]+, Stack Size 0//; s/, Local Memory Size ([0-9]+)/ local \1/; s/Shared Memory Size/smem/' | cut -c1-150
