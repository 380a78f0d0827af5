#!/bin/bash
# One call: rounds 2 and 3 of wave2-run4.sh's wavefront AoS (.gpu/binz/pr-aos.gz) vs SoA
# (this binary) comparison, the binaries' order alternating between rounds.
# Carried: .gl, .gpu, target/release/pathregen.
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
B=$PWD/target/release/pathregen; S=$PWD/.gpu
$B devices > /dev/null 2>&1 || export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
gunzip -c $S/binz/pr-aos.gz > /tmp/pr-aos; chmod +x /tmp/pr-aos
cd $OUT; $B devices > devices.txt 2>&1; cat devices.txt
CB="$S/scenes/cornell-box/cornell-box.gltf"
SIB="$S/scenes/sibenik/sibenik-lit.gltf --camera-pos=-17,-11,0 --camera-target=10,-9,0 --fov 70"
SPO="$S/scenes/sponza-dabrovic/sponza-dabrovic-skylight.gltf --camera-pos=-13,3,0 --camera-target=10,5,0 --fov 70"
for r in 2 3; do
  [ $r = 2 ] && ORDER="$B /tmp/pr-aos" || ORDER="/tmp/pr-aos $B"
  for v in $ORDER; do for sc in cornell sibenik sponza; do
    case $sc in cornell) A="$CB";; sibenik) A="$SIB";; sponza) A="$SPO";; esac
    for m in pr wavefront; do
      echo "$(basename $v) $r $sc $m $(timeout 30 $v render $A --mode $m --width 1024 --height 1024 --spp 16 --no-png -o /tmp/x.exr 2>/dev/null | grep -E 'Mrays|^waves' | tr -s ' ' | tr '\n' ' ')" >> wavefront-ab.txt
    done; done; done
done
cat wavefront-ab.txt
