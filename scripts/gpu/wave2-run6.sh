#!/bin/bash
# One call: a variant binary .gpu/binz/$V.gz (default pp20: triangle postponing,
# glsl/bvh.glsl BVH_POSTPONE_TRIANGLES=20 built with PATHREGEN_GLSL_DEFINES; presplit:
# obvhs's triangle pre-splitting in src/scene/bvh.rs) against this binary, in
# alternating rounds on one card, with both binaries' kernel statistics.
#   V=presplit bash scripts/gpu/wave2-run6.sh
# Carried: .gl, .gpu, target/release/pathregen.
V=${V:-pp20}
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; mkdir -p /tmp/bin; cp target/release/pathregen /tmp/bin/base
gunzip -c $S/binz/$V.gz > /tmp/bin/$V; chmod +x /tmp/bin/$V
/tmp/bin/base devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
cd $OUT; /tmp/bin/base devices > devices.txt 2>&1; cat devices.txt
for v in base $V; do
  timeout 30 /tmp/bin/$v bench --shared $S --scenes sibenik --time 0.3 --spp 2 --kernel-stats 2>/dev/null \
    | grep -E "trace_rays|regenerate_paths" | sed "s|^|$v: |" >> kernel-stats.txt
done
for r in 1 2; do
  [ $r = 1 ] && SC=cornell-box,sibenik,sponza-dabrovic || SC=cornell-box,sibenik
  for v in base $V; do
    timeout 60 /tmp/bin/$v bench --shared $S --scenes $SC --time 0.5 --spp 2 > bench-$v-$r.md 2>/dev/null
    echo "$v $r $(grep '^| [cs]' bench-$v-$r.md | cut -d'|' -f2,6,7,8,9 | tr -s ' ' | tr '\n' ' ')" >> ab.txt
  done
done
tar czf $V.tar.gz *.md kernel-stats.txt ab.txt devices.txt; rm -f bench-*.md
echo "=== kernel stats"; cut -c1-160 kernel-stats.txt
echo "=== A/B (scene | primary best/median | random best/median | NO | PR)"; cat ab.txt
