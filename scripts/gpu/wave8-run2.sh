#!/bin/bash
# One call (#13): the BVH builder's quality, bench --bvh-build medium against slow in
# alternating rounds, then the scaling scenes with each. Binary: .gpu/binz/base.gz.
#   bash scripts/gpu/wave8-run2.sh     carry: .gl, .gpu
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; W=/tmp/w2; R=$W/res; mkdir -p $R
gzip -dc .gpu/binz/base.gz > $W/base; chmod +x $W/base; B=$W/base
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
nvidia-smi --query-gpu=name,uuid --format=csv,noheader | tee $OUT/card.txt
for r in 1 2; do for q in slow medium; do
  timeout 100 $B bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 --bvh-build $q --json $R/bench-$q-$r.json > $R/bench-$q-$r.md 2>&1
  echo "$q $r rc $?" >> $OUT/ab.txt
  grep -E "^\| (cornell|sibenik|sponza)" $R/bench-$q-$r.md | sed "s/^/$q r$r /" >> $OUT/ab.txt
done; cd $W && tar czf $OUT/results.tar.gz res; cd - > /dev/null; done
for q in medium slow; do
  timeout 150 $B bench --scaling 1e6,1e7 --time 0.5 --bvh-build $q --json $R/scaling-$q.json > $R/scaling-$q.md 2>&1
  echo "scaling $q rc $?" >> $OUT/ab.txt
  grep -E "^\| [0-9]" $R/scaling-$q.md | sed "s/^/$q /" >> $OUT/ab.txt
  cd $W && tar czf $OUT/results.tar.gz res; cd - > /dev/null
done
echo "=== build round | scene | tris | shading | BVH ms | primary | diffuse | random | NO | PR"
grep -v "rc " $OUT/ab.txt | sed -E 's/\| [a-z +,]*(textures|specular|lambert)[a-z +,]* \|/|/' | cut -c1-170
grep "rc " $OUT/ab.txt | tr '\n' ' '; echo
