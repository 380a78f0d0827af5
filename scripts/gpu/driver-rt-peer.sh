#!/bin/bash
# The driver-rt peer (#13, deliverable 4) on one card: `bench --peer driver-rt` on the
# shared scenes, our compute traversal and the driver's ray tracing on the same 8M
# primary and random rays a dispatch (5 repeats each), in one process. First, where the
# validation layers were carried (vulkan-validationlayers_*.deb in .gl), a small run
# with PATHREGEN_VALIDATION=1 and the peer's test (.gpu/bin/rt_peer-test, the binary of
# tests/rt_peer.rs), which fail on any validation message.
# Carried: .gl, .gpu (scenes/, reference/ as in ../shared), target/release/pathregen.
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
B=$PWD/target/release/pathregen; S=$PWD/.gpu
if ! $B devices > $OUT/devices.txt 2>&1; then
  export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
  $B devices > $OUT/devices.txt 2>&1
fi
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv > $OUT/nvidia-smi.txt 2>&1
cd $OUT
if ls /usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json > /dev/null 2>&1; then
  PATHREGEN_VALIDATION=1 timeout 120 $B bench --shared $S --peer driver-rt --scenes cornell-box,sibenik \
    --rays 262144 --repeats 2 --width 64 --height 64 --spp 1 --time 0.2 > validation.md 2>&1
  if [ -x $S/bin/rt_peer-test ]; then timeout 120 $S/bin/rt_peer-test --nocapture > rt-peer-test.txt 2>&1; fi
fi
timeout 400 $B bench --shared $S --peer driver-rt --time 0.5 --spp 2 --json bench-driver-rt.json \
  > bench-driver-rt.md 2> bench-driver-rt.err
echo "=== validation run (driver-rt lines)"; grep -E "driver-rt|error|Error" validation.md 2>/dev/null | cut -c1-600
echo "=== rt_peer test"; tail -5 rt-peer-test.txt 2>/dev/null
echo "=== stderr"; tail -5 bench-driver-rt.err
echo "=== bench"; cat bench-driver-rt.md
