#!/bin/bash
# One call (#13): how PR's throughput depends on the lanes of a batch and on Tr. At 80
# registers an H100/H200 SM keeps 12 workgroups of 64 lanes (768 lanes), 101 376 on 132
# SMs; the default 2^18 lanes are 2.59 such waves. bench (PR and NO at 512x512, 64 spp)
# with --lanes L and --tr T, then a second round of the main settings.
# Binary: .gpu/binz/lanes.gz.
#   bash scripts/gpu/wave10-run1.sh     carry: .gl, .gpu
W=/tmp/w10; BINS="lanes"
. scripts/gpu/common.sh
gpu_setup
B=$W/lanes
sweep() {  # $1: tag, then bench flags
  local tag=$1; shift
  timeout 80 $B bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --rays 2097152 --repeats 3 --time 0.5 "$@" --json $R/bench-$tag.json > $R/bench-$tag.md 2>&1
  echo "$tag rc $?" >> $OUT/ab.txt
  grep -E "^\| (cornell|sibenik|sponza)" $R/bench-$tag.md | cut -d'|' -f2,9,10,11,12,13 | sed "s/^/$tag |/" >> $OUT/ab.txt
}
sweep default-1 --kernel-stats
sweep L101376 --lanes 101376
sweep L202752 --lanes 202752
sweep L304128 --lanes 304128
sweep L135168 --lanes 135168
sweep L1048576 --lanes 1048576
sweep T300 --tr 300
sweep T300-L101376 --tr 300 --lanes 101376
gpu_pack
sweep default-2
sweep L101376-2 --lanes 101376
sweep L202752-2 --lanes 202752
sweep T300-2 --tr 300
gpu_pack
grep -E "Register Count" $R/bench-default-1.md | grep -E "regenerate|close" | sed -E 's/, Binary Size.*//'
echo "=== tag | scene | NO | PR | PR/NO | NO regen/close ms | PR regen/close ms"
grep -v " rc " $OUT/ab.txt
grep " rc " $OUT/ab.txt | tr '\n' ' '; echo
