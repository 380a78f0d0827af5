# Sourced by wave2-run4.sh and wave2-run7.sh: the preset cameras of Sibenik and Sponza,
# and one round of the wavefront AoS/SoA comparison.
#   wavefront_round ROUND BINARY...   appends PR and wavefront Mrays/s of each binary
#                                     (1024x1024, 16 spp) to ./wavefront-ab.txt
# Needs S (the carried shared folder).
CB="$S/scenes/cornell-box/cornell-box.gltf"
SIB="$S/scenes/sibenik/sibenik-lit.gltf --camera-pos=-17,-11,0 --camera-target=10,-9,0 --fov 70"
SPO="$S/scenes/sponza-dabrovic/sponza-dabrovic-skylight.gltf --camera-pos=-13,3,0 --camera-target=10,5,0 --fov 70"
wavefront_round() {
  local r=$1; shift
  for v in "$@"; do for sc in cornell sibenik sponza; do
    case $sc in cornell) A="$CB";; sibenik) A="$SIB";; sponza) A="$SPO";; esac
    for m in pr wavefront; do
      echo "$(basename $v) $r $sc $m $(timeout 30 $v render $A --mode $m --width 1024 --height 1024 --spp 16 --no-png -o /tmp/x.exr 2>/dev/null | grep -E 'Mrays|^waves' | tr -s ' ' | tr '\n' ' ')" >> wavefront-ab.txt
    done; done; done
}
