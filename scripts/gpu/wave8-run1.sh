#!/bin/bash
# One call (#13): the megakernel's experimental schedules against the default, Table 1
# and study with each. Build the binaries with scripts/gpu/wave8-build.sh, which puts
# each gzipped in .gpu/binz/NAME.gz:
#   old      c9a0d55, before trace_pair (does trace_bvh as trace_pair's one-ray case cost?)
#   base     HEAD, default build
#   pair     HEAD, PATHREGEN_GLSL_DEFINES=PAIRED_SHADOW_RAYS
#   refill4  HEAD, PATHREGEN_GLSL_DEFINES=MEGAKERNEL_REFILL=4 (shade once half waits)
#   refill8  HEAD, PATHREGEN_GLSL_DEFINES=MEGAKERNEL_REFILL=8 (once all wait)
# About 85 s a binary and round on an H100 (bench 0.5 s a mode, then Table 1), then
# study (~10 s a binary). Few files come back from a call, so everything but the
# summaries is in $OUT/results.tar.gz.
#   bash scripts/gpu/wave8-run1.sh     carry: .gl, .gpu
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; W=/tmp/w; R=$W/res; mkdir -p $R
BINS=${BINS:-old base pair refill4 refill8}
for b in $BINS; do gzip -dc .gpu/binz/$b.gz > $W/$b; chmod +x $W/$b; done
B=$W/$(echo $BINS | cut -d' ' -f1)
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
$B devices 2>&1 | head -1; nvidia-smi --query-gpu=name,uuid --format=csv,noheader | tee $OUT/card.txt
for r in $(seq ${ROUNDS:-1}); do for b in $BINS; do
  ks=""; [ $r = 1 ] && ks="--kernel-stats"
  timeout 150 $W/$b bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 $ks --json $R/bench-$b-$r.json > $R/bench-$b-$r.md 2>&1
  echo "$b $r rc $?" >> $OUT/ab.txt
  grep -E "^\| (cornell|sibenik|sponza)" $R/bench-$b-$r.md | sed "s/^/$b r$r /" >> $OUT/ab.txt
  grep -E "Register Count" $R/bench-$b-$r.md | sed "s/^/$b /" >> $OUT/kernel-stats.txt
done
[ $r = 1 ] && [ -z "$NOTABLE" ] && for b in $BINS; do
  timeout 150 $W/$b table1 --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --markdown $R/table1-$b.md > $R/table1-$b.out 2>&1; echo "table1 $b rc $?"
done; done
cd $W && tar czf $OUT/results.tar.gz res; cd - > /dev/null
# The BVH builder's quality: base again with bench --bvh-build slow (HEAD has the flag;
# base's own bench above is the medium build).
if $W/base bench --help 2>/dev/null | grep -q bvh-build && [ -z "$NOBVH" ]; then
  timeout 100 $W/base bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 --bvh-build slow --json $R/bench-bvh-slow.json > $R/bench-bvh-slow.md 2>&1
  echo "bvh-slow 1 rc $?" >> $OUT/ab.txt
  grep -E "^\| (cornell|sibenik|sponza)" $R/bench-bvh-slow.md | sed "s/^/bvh-slow r1 /" >> $OUT/ab.txt
  cd $W && tar czf $OUT/results.tar.gz res; cd - > /dev/null
fi
# study (Cornell box against its 16k-spp reference): NO, PR and the wavefront with the
# default binary, PR with each other one.
[ -z "$NOSTUDY" ] && for b in $BINS; do
  set_="--setting pr"; [ $b = base ] && set_="--setting no --setting pr --setting wavefront"
  mkdir -p $R/study-$b
  timeout 100 $W/$b study $S/scenes/cornell-box/cornell-box.gltf --reference $S/reference/cornell-box/cornell-box-16k.exr $set_ --min-time 0.1 --max-time 1.6 --json $R/study-$b/study.json > $R/study-$b.out 2>&1
  echo "study $b rc $?"
done
cd $W && tar czf $OUT/results.tar.gz res
for b in $BINS; do echo "=== table1 $b: scene | variant | NO | PR | WF (Mrays/s)"; grep -E "^\| (cornell|sib|spo)" $R/table1-$b.md | cut -d'|' -f2,3,8,9,16,17,18,19 | cut -c1-140; done
echo "=== bin round | scene | tris | shading | BVH ms | primary | diffuse | random | NO | PR"
grep -v " rc " $OUT/ab.txt | sed -E 's/\| [a-z +,]*(textures|specular|lambert)[a-z +,]* \|/|/' | cut -d'|' -f1-10 | cut -c1-150
grep rc $OUT/ab.txt | tr '\n' ' '; echo
for b in $BINS; do grep -E "^\| (no|pr|wavefront)" $R/study-$b.out 2>/dev/null | sed "s/^/study $b /" | cut -c1-150; done
grep -E "regenerate_paths|close_paths" $OUT/kernel-stats.txt | sed -E 's/, Binary Size [0-9]+, Stack Size 0//; s/, Local Memory Size ([0-9]+)/ local \1/; s/Shared Memory Size/smem/' | cut -c1-150
