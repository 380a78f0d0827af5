#!/bin/bash
# Follow-up to wave2-run2.sh: the parts whose files did not come back (8 files at most per
# call), packed into one tarball; the scaling benchmark in two pieces; a longer traversal A/B.
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
B=$PWD/target/release/pathregen; S=$PWD/.gpu
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
R=$OUT/r; mkdir -p $R; cd $R
$B devices > devices.txt 2>&1
SIB="$S/scenes/sibenik/sibenik-lit.gltf --camera-pos=-17,-11,0 --camera-target=10,-9,0 --fov 70"
SPO="$S/scenes/sponza-dabrovic/sponza-dabrovic-skylight.gltf --camera-pos=-13,3,0 --camera-target=10,5,0 --fov 70"
for r in 1 2 3; do for v in $S/bin/pathregen-bd21629 $B; do echo "$(basename $v) run $r: $(timeout 40 $v bench --shared $S --scenes sibenik --time 1 --spp 2 2>/dev/null | grep '^| [cs]' | cut -d'|' -f2,6,7,8,9 | tr '\n' ' ')" >> traversal-ab.txt; done; done
timeout 120 $B bench --scaling 1e3,1e4,1e5,1e6 --json scaling-small.json > scaling-small.md 2> scaling-small.err
for sc in sibenik sponza; do
  case $sc in sibenik) A="$SIB";; sponza) A="$SPO";; esac
  timeout 30 $B render $A --width 1280 --height 720 --time 10 --filter --preview-dir fig4-$sc -o fig4-$sc-10s.exr > fig4-$sc.txt 2>&1
  timeout 20 $B render $A --width 1280 --height 720 --time 1 --filter -o fig4-$sc-1s.exr > fig4-$sc-1s.txt 2>&1
  rm -f fig4-$sc-*.exr
done
timeout 150 $B bench --scaling 1e7 --json scaling-10m.json > scaling-10m.md 2> scaling-10m.err
cd $OUT; tar czf results.tar.gz r
echo "=== traversal"; cat r/traversal-ab.txt
echo "=== scaling"; cat r/scaling-small.md r/scaling-10m.md; tail -3 r/scaling-small.err r/scaling-10m.err
for sc in sibenik sponza; do echo "=== fig4 $sc"; grep -E "samples per pixel|wall|previews|Mrays" r/fig4-$sc.txt r/fig4-$sc-1s.txt; done
