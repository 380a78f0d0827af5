#!/bin/bash
# GPU run 1 of the second wave's session 3: the filter's cost and RMSE (#12, via
# scripts/filter-study.sh on the Cornell box), Fig. 4 (#12: Sibenik and Sponza, raw and
# filtered previews at growing intervals up to 10 s), the baseline bench, Table 1 and
# the default render (#8, #13). Carried: .gl, .gpu, target/release/pathregen. Results
# are copied into $OUT as each step ends; short tables are printed last.
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
B=$PWD/target/release/pathregen; S=$PWD/.gpu; ROOT=$PWD
if ! $B devices > $OUT/devices.txt 2>&1; then export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json; $B devices > $OUT/devices.txt 2>&1; fi
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv > $OUT/nvidia-smi.txt 2>&1
cd $OUT
( time $B render -o default.exr > default.txt 2>&1 ) 2>> default.txt
SIB="$S/scenes/sibenik/sibenik-lit.gltf --camera-pos=-17,-11,0 --camera-target=10,-9,0 --fov 70"
SPO="$S/scenes/sponza-dabrovic/sponza-dabrovic-skylight.gltf --camera-pos=-13,3,0 --camera-target=10,5,0 --fov 70"
for sc in sibenik sponza; do
  case $sc in sibenik) A="$SIB";; sponza) A="$SPO";; esac
  # Fig. 4: progressive previews (raw and filtered) at 0.1, 0.2, 0.4 ... s up to 10 s, 1280x720
  timeout 60 $B render $A --width 1280 --height 720 --time 10 --filter --preview-dir fig4-$sc -o fig4-$sc.exr > fig4-$sc.txt 2>&1
  # frame rate of a 1-spp preview, raw and with the filter: 1 spp renders, timed
  timeout 60 $B render $A --width 1280 --height 720 --spp 1 --filter --no-png -o /tmp/f1.exr > fig4-$sc-1spp.txt 2>&1
done
# The filter (#12): cost at 512x512 and 1920x1080, RMSE raw vs filtered at 1-64 spp
# (scripts/filter-study.sh without its checker-box reference and preview-overhead runs,
# measured on lavapipe already).
mkdir -p filter-study
timeout 150 $B filter-study --reference $S/reference/cornell-box/cornell-box-16k.exr --reference-rmse 0.0014 \
  --name cornell-box --sweep --timing 512x512,1920x1080 --json filter-study/filter-cornell-box.json \
  > filter-study/filter-cornell-box.md 2> filter-study/filter-cornell-box.err
for sc in ceiling-lamp cove; do timeout 60 $B filter-study $ROOT/scenes/study/$sc.gltf --reference $ROOT/scenes/study/reference/$sc-a.exr \
  --reference $ROOT/scenes/study/reference/$sc-b.exr --name $sc --timing "" --json filter-study/filter-$sc.json \
  > filter-study/filter-$sc.md 2> filter-study/filter-$sc.err; done
timeout 150 $B bench --shared $S --kernel-stats --all-features --json bench.json > bench.md 2> bench.err
# traversal A/B: the commit before the node-decode change, then this one, twice
for r in 1 2; do for v in $S/bin/pathregen-bd21629 $B; do echo "$(basename $v) run $r: $($v bench --shared $S --scenes cornell-box,sibenik --time 0.5 --spp 2 2>/dev/null | grep '^| [cs]' | cut -d'|' -f2,6,7,9 | tr '\n' ' ')" >> traversal-ab.txt; done; done
timeout 150 $B bench --scaling 1e3,1e4,1e5,1e6,1e7 --json scaling.json > scaling.md 2> scaling.err
timeout 90 $B table1 --shared $S --json table1.json --markdown table1.md > /dev/null 2> table1.err
timeout 90 $B table1 --shared $S --integrator bdpt --json table1-bdpt.json --markdown table1-bdpt.md > /dev/null 2> table1-bdpt.err
echo "=== default"; grep -E "wall|longest|samples" default.txt
for sc in sibenik sponza; do echo "=== fig4 $sc"; grep -E "samples per pixel|wall|previews|Mrays|filter" fig4-$sc.txt | head; grep -E "wall|filter|Mrays" fig4-$sc-1spp.txt; ls fig4-$sc | head -40 | tr '\n' ' '; echo; done
echo "=== filter"; grep -E -i "ms|spp \||^\| *[0-9]" filter-study/filter-cornell-box.md | head -30; head -12 filter-study/filter-ceiling-lamp.md
echo "=== bench"; grep -v "^cornell\|^sibenik\|^sponza" bench.md | head -20; grep -i "register\|spill" bench.md | head -8; cat scaling.md; cat traversal-ab.txt; grep "^|" table1.md | cut -c1-200; grep "^|" table1-bdpt.md | cut -c1-200
