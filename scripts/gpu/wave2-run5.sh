#!/bin/bash
# The driver-rt peer alone, for a short device window: a validation run, the peer's test,
# then the peer bench on two scenes. Carried: .gl (with vulkan-validationlayers), .gpu,
# target/release/pathregen.
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
B=$PWD/target/release/pathregen; S=$PWD/.gpu
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
cd $OUT; $B devices > devices.txt 2>&1
PATHREGEN_VALIDATION=1 timeout 40 $B bench --shared $S --peer driver-rt --scenes cornell-box \
  --rays 262144 --repeats 2 --width 64 --height 64 --spp 1 --time 0.2 > validation.md 2>&1
timeout 40 $S/bin/rt_peer-test --nocapture > rt-peer-test.txt 2>&1
timeout 70 $B bench --shared $S --peer driver-rt --scenes cornell-box,sibenik --time 0.3 --spp 2 \
  --json bench-driver-rt.json > bench-driver-rt.md 2> bench-driver-rt.err
SPO="$S/scenes/sponza-dabrovic/sponza-dabrovic-skylight.gltf --camera-pos=-13,3,0 --camera-target=10,5,0 --fov 70"
timeout 20 $B render $SPO --width 1280 --height 720 --time 1 --filter -o fig4-sponza-1s.exr > /tmp/fig4-sponza-1s.txt 2>&1
rm -f fig4-sponza-1s.exr fig4-sponza-1s.filtered.exr
echo "=== fig4 sponza 1 s"; grep -E "samples per pixel|Mrays" /tmp/fig4-sponza-1s.txt
echo "=== validation"; grep -E "driver-rt|rror" validation.md | cut -c1-400 | head -12
echo "=== rt_peer test"; tail -4 rt-peer-test.txt; echo "=== stderr"; tail -4 bench-driver-rt.err
echo "=== bench"; cat bench-driver-rt.md
