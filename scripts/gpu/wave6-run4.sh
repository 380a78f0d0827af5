#!/bin/bash
# One call (#13, session 10): the traversal stack and the watertight test, warm. This
# binary ("head": a 32-entry stack, watertight) against the binaries of .gpu/binz/ named
# in $V, built from the same tree with PATHREGEN_GLSL_DEFINES:
#   s16 = BVH_STACK_SIZE=16, s8 = BVH_STACK_SIZE=8, imprecise = BVH_IMPRECISE
# in two alternating rounds of bench (the three shared scenes, 64 spp), and each one's
# kernel statistics on Sibenik.
#   V="s16 s8 imprecise" bash scripts/gpu/wave6-run4.sh     carry: .gl, .gpu, target/release/pathregen
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
V=${V:-s16 s8 imprecise}
S=$PWD/.gpu; mkdir -p /tmp/w /tmp/bin; B=$PWD/target/release/pathregen; cp $B /tmp/bin/head
for v in $V; do gunzip -c $S/binz/$v.gz > /tmp/bin/$v; chmod +x /tmp/bin/$v; done
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
$B devices 2>&1 | head -1
for v in head $V; do
  timeout 60 /tmp/bin/$v bench --shared $S --scenes sibenik --time 0.1 --spp 4 --kernel-stats 2>/dev/null | grep -E "^sibenik (trace_rays \(closest|regenerate_paths)" | cut -d, -f1,4 | sed "s|^|$v: |" >> $OUT/kernel-stats.txt
done
for r in 1 2; do for v in head $V; do
  timeout 120 /tmp/bin/$v bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.1 --json /tmp/w/ab-$v-$r.json > /tmp/w/ab-$v-$r.md 2>/tmp/w/ab-$v-$r.err
  grep -E '^\| (cornell|sib|spo)' /tmp/w/ab-$v-$r.md | cut -d'|' -f2,6-10 | tr -s ' ' | sed "s|^|$v $r |" >> $OUT/ab.txt
done; done
cd /tmp/w && tar czf $OUT/wave6-run4.tar.gz *
echo "=== kernel stats"; cat $OUT/kernel-stats.txt
echo "=== A/B (binary round | scene | primary | diffuse | random | NO | PR Mrays/s)"; cat $OUT/ab.txt
