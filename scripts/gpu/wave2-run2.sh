#!/bin/bash
# The same measurements as wave2-run1.sh, ordered by priority for a short device window
# (each step copies its results into $OUT as it ends, so a run cut short still returns
# what finished). Carried: .gl, .gpu, target/release/pathregen.
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
B=$PWD/target/release/pathregen; S=$PWD/.gpu; ROOT=$PWD
if ! $B devices > $OUT/devices.txt 2>&1; then export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json; $B devices > $OUT/devices.txt 2>&1; fi
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv > $OUT/nvidia-smi.txt 2>&1
cd $OUT
SIB="$S/scenes/sibenik/sibenik-lit.gltf --camera-pos=-17,-11,0 --camera-target=10,-9,0 --fov 70"
SPO="$S/scenes/sponza-dabrovic/sponza-dabrovic-skylight.gltf --camera-pos=-13,3,0 --camera-target=10,5,0 --fov 70"
timeout 100 $B bench --shared $S --kernel-stats --all-features --json bench.json > bench.md 2> bench.err
mkdir -p filter-study
timeout 40 $B filter-study --reference $S/reference/cornell-box/cornell-box-16k.exr --reference-rmse 0.0014 \
  --name cornell-box --timing 512x512,1920x1080 --json filter-study/filter-cornell-box.json \
  > filter-study/filter-cornell-box.md 2> filter-study/filter-cornell-box.err
for sc in sibenik sponza; do
  case $sc in sibenik) A="$SIB";; sponza) A="$SPO";; esac
  timeout 30 $B render $A --width 1280 --height 720 --time 10 --filter --preview-dir fig4-$sc -o fig4-$sc.exr > fig4-$sc.txt 2>&1
  timeout 20 $B render $A --width 1280 --height 720 --spp 1 --filter --no-png -o /tmp/f1.exr > fig4-$sc-1spp.txt 2>&1
done
for r in 1 2; do for v in $S/bin/pathregen-bd21629 $B; do echo "$(basename $v) run $r: $(timeout 40 $v bench --shared $S --scenes cornell-box,sibenik --time 0.5 --spp 2 2>/dev/null | grep '^| [cs]' | cut -d'|' -f2,6,7,9 | tr '\n' ' ')" >> traversal-ab.txt; done; done
timeout 80 $B table1 --shared $S --json table1.json --markdown table1.md > /dev/null 2> table1.err
timeout 80 $B table1 --shared $S --integrator bdpt --json table1-bdpt.json --markdown table1-bdpt.md > /dev/null 2> table1-bdpt.err
timeout 100 $B bench --scaling 1e3,1e4,1e5,1e6,1e7 --json scaling.json > scaling.md 2> scaling.err
echo "=== bench"; grep "^|\|all features" bench.md | cut -c1-220; grep -i "register\|spill" bench.md | head -6
echo "=== filter"; grep -i " ms\|^| *[0-9]" filter-study/filter-cornell-box.md | head -16
for sc in sibenik sponza; do echo "=== fig4 $sc"; grep -E "samples per pixel|wall|previews|Mrays" fig4-$sc.txt | head -5; grep -E "wall|Mrays" fig4-$sc-1spp.txt; ls fig4-$sc | wc -l; done
echo "=== traversal"; cat traversal-ab.txt
echo "=== table1"; grep "^|" table1.md | cut -c1-200; grep "^|" table1-bdpt.md | cut -c1-200
echo "=== scaling"; cat scaling.md
