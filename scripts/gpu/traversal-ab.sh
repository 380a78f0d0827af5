#!/bin/bash
# Traversal A/B on one card in one call: every binary in .gpu/binz (built with
# PATHREGEN_GLSL_DEFINES variants of glsl/bvh.glsl, gzipped to fit the carry) and the
# baseline .gpu/bin/pathregen-bd21629, in alternating rounds. Carried: .gl, .gpu.
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
S=$PWD/.gpu; mkdir -p /tmp/bin; cp $S/bin/pathregen-bd21629 /tmp/bin/base
for z in $S/binz/*.gz; do n=$(basename $z .gz); gunzip -c $z > /tmp/bin/$n; chmod +x /tmp/bin/$n; done
/tmp/bin/base devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
cd $OUT; /tmp/bin/base devices > devices.txt 2>&1; cat devices.txt
for v in /tmp/bin/*; do
  timeout 30 $v bench --shared $S --scenes sibenik --time 0.3 --spp 2 --kernel-stats 2>/dev/null | grep -E "trace_rays|regenerate_paths" | sed "s|^|$(basename $v): |" >> kernel-stats.txt
done
for r in 1 2; do for v in /tmp/bin/*; do
  timeout 60 $v bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --time 0.5 --spp 2 > bench-$(basename $v)-$r.md 2>/dev/null
  echo "$(basename $v) $r $(grep '^| [cs]' bench-$(basename $v)-$r.md | cut -d'|' -f2,6,7,8,9 | tr -s ' ' | tr '\n' ' ')" >> ab.txt
done; done
tar czf ab.tar.gz *.md kernel-stats.txt ab.txt devices.txt
echo "=== kernel stats"; cut -c1-160 kernel-stats.txt; echo "=== A/B (scene | primary best/median | random best/median | NO | PR)"; cat ab.txt
