#!/bin/bash
# One call: rounds 2 and 3 of wave2-run4.sh's wavefront AoS (.gpu/binz/pr-aos.gz) vs SoA
# (this binary) comparison, the binaries' order alternating between rounds.
# Carried: .gl, .gpu, target/release/pathregen.
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
HERE=$(realpath "$(dirname "$0")"); B=$PWD/target/release/pathregen; S=$PWD/.gpu
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
gunzip -c $S/binz/pr-aos.gz > /tmp/pr-aos; chmod +x /tmp/pr-aos
cd $OUT; $B devices > devices.txt 2>&1; cat devices.txt
. "$HERE/wavefront-ab.sh"
wavefront_round 2 $B /tmp/pr-aos
wavefront_round 3 /tmp/pr-aos $B
cat wavefront-ab.txt
