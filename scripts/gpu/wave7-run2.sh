#!/bin/bash
# One call (#13, session 11): refilling lanes in trace_rays and the near/far word decode,
# in Vulkan. Binaries in .gpu/binz: base (before), new (bvh_step + refill), words (new
# with BVH_DECODE_WORDS; run 3: wlocal, words with BVH_TRACE_LOCAL). Two alternating rounds of bench over the three scenes, each
# ray set also traced by 135 168 refilling lanes.
#   bash scripts/gpu/wave7-run2.sh     carry: .gl, .gpu, target/release/pathregen
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; W=/tmp/w; mkdir -p $W
for b in ${BINS:-base new words}; do gzip -dc .gpu/binz/$b.gz > $W/$b; chmod +x $W/$b; done
B=$W/$(echo ${BINS:-base} | cut -d' ' -f1)
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
$B devices 2>&1 | head -1; nvidia-smi --query-gpu=name,uuid --format=csv,noheader
for r in $(seq ${ROUNDS:-2}); do for b in ${BINS:-base new words}; do
  ks=""; [ $r = 1 ] && ks="--kernel-stats"
  timeout 200 $W/$b bench --shared $S --scenes ${SCENES:-cornell-box,sibenik,sponza-dabrovic} --time 0.5 --persistent-lanes ${LANES:-135168} $ks --json $OUT/bench-$b-$r.json > $W/bench-$b-$r.md 2>&1
  echo "$b $r rc $?" >> $OUT/ab.txt
  grep -E "^\| (cornell|sibenik|sponza)" $W/bench-$b-$r.md | sed "s/^/$b r$r /" >> $OUT/ab.txt
  grep -E "Register Count" $W/bench-$b-$r.md | sed "s/^/$b /" >> $OUT/kernel-stats.txt
done; done
cd $W && tar czf $OUT/wave7-run2.tar.gz bench-*.md
echo "=== bin round | scene | tris | shading | BVH ms | primary | diffuse | random | NO | PR; then | scene | set | one lane per ray | refilling | ratio |"
grep -v " rc " $OUT/ab.txt | sed -E 's/\| [a-z +,]*(textures|specular|lambert)[a-z +,]* \|/|/' | cut -d'|' -f1-10 | cut -c1-150
grep rc $OUT/ab.txt | tr '\n' ' '; echo
grep -E "trace_rays|regenerate_paths" $OUT/kernel-stats.txt | sed -E 's/, Binary Size [0-9]+, Stack Size 0//; s/, Local Memory Size ([0-9]+)/ local \1/; s/Shared Memory Size/smem/' | cut -c1-150
