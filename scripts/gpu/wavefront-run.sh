#!/bin/bash
# The wavefront on the GPU, and the second traversal A/B round, in one call.
# Carried: .gl, .gpu (binz/pr-dec0.gz is this commit's binary; dec1/dec3 the decode
# variants of glsl/bvh.glsl built with PATHREGEN_GLSL_DEFINES=BVH_DECODE=N).
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; mkdir -p /tmp/bin; cp $S/bin/pathregen-bd21629 /tmp/bin/base
for z in $S/binz/*.gz; do n=$(basename $z .gz); gunzip -c $z > /tmp/bin/$n; chmod +x /tmp/bin/$n; done
B=/tmp/bin/pr-dec0
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
R=$OUT/r; mkdir -p $R; cd $R; $B devices > devices.txt 2>&1; cat devices.txt
# 1. The wavefront renders PR's samples on this GPU too.
CB="$S/scenes/cornell-box/cornell-box.gltf"
for m in pr wavefront; do timeout 30 $B render $CB --mode $m --width 512 --height 512 --spp 64 --no-png -o /tmp/cb-$m.exr > render-$m.txt 2>&1; done
timeout 20 $B compare /tmp/cb-wavefront.exr /tmp/cb-pr.exr > compare-wf-pr.txt 2>&1
# 2. Table 1 with the wavefront column (512x512, 4 spp, c 0.01, Tr 100).
timeout 150 $B table1 --shared $S --json table1.json --markdown table1.md > /dev/null 2> table1.err
# 3. Traversal A/B, round 2: the decode variants against the baseline, alternating.
for r in 1 2; do for v in base pr-dec0 pr-dec1 pr-dec3; do
  echo "$v $r $(timeout 60 /tmp/bin/$v bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 --spp 2 2>/dev/null | grep '^| [cs]' | cut -d'|' -f2,6,7,8,9 | tr -s ' ' | tr '\n' ' ')" >> ab2.txt
done; done
# 4. Equal-time error on the Cornell box: NO, PR and the wavefront.
timeout 100 $B study $CB --reference $S/reference/cornell-box/cornell-box-16k.exr --reference-rmse 0.0014 \
  --setting no --setting pr --setting wavefront --min-time 0.1 --max-time 6.4 --json study.json > study.txt 2>&1
cd $OUT; tar czf r.tar.gz r
echo "=== wavefront vs PR (512x512, 64 spp)"; grep -E "Mrays|waves|wall" r/render-*.txt; grep -E "relative bias|rmse \(all\)" r/compare-wf-pr.txt
echo "=== table1"; grep "^|" r/table1.md | cut -c1-330; tail -3 r/table1.err
echo "=== traversal A/B 2"; cat r/ab2.txt
echo "=== study"; tail -15 r/study.txt
