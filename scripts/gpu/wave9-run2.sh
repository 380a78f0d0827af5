#!/bin/bash
# One call (#13): the BVH builder's settings on one binary (both.gz): the slow preset
# (the default) against slow with leaves of at most 2 and 1 triangles, and very-slow with
# 3 and 2; slow again last, to see drift. Binary: .gpu/binz/both.gz.
#   bash scripts/gpu/wave9-run2.sh     carry: .gl, .gpu
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; W=/tmp/w2; R=$W/res; mkdir -p $R
gzip -dc .gpu/binz/both.gz > $W/b; chmod +x $W/b; B=$W/b
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
nvidia-smi --query-gpu=name,uuid --format=csv,noheader | tee $OUT/card.txt
CONFIGS=${CONFIGS:-"slow/3 slow/2 slow/1 very-slow/3 very-slow/2 slow/3"}
i=0; for c in $CONFIGS; do i=$((i+1)); q=${c%/*}; l=${c#*/}
  timeout 100 $B bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 --bvh-build $q --bvh-leaf-triangles $l --json $R/bench-$i-$q-$l.json > $R/bench-$i-$q-$l.md 2>&1
  echo "$i $q/$l rc $?" >> $OUT/ab.txt
  grep -E "^\| (cornell|sibenik|sponza)" $R/bench-$i-$q-$l.md | sed "s/^/$i $q\/$l /" >> $OUT/ab.txt
  cd $W && tar czf $OUT/results.tar.gz res; cd - > /dev/null
done
echo "=== n build | scene | tris | shading | BVH ms | primary | diffuse | random | NO | PR"
grep -v " rc " $OUT/ab.txt | sed -E 's/\| [a-z +,]*(textures|specular|lambert)[a-z +,]* \|/|/' | cut -d'|' -f1-10 | cut -c1-150
grep rc $OUT/ab.txt | tr '\n' ' '; echo
