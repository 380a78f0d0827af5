#!/bin/bash
# One call (#13). 1. PR with only the lanes the GPU runs at once starting paths
# (dispatch_flag::RESIDENT_LANES, --resident-lanes true) against every lane of the batch
# (--resident-lanes false, as before): at 80 registers an H100/H200 SM keeps 12
# workgroups of 64 lanes (768 lanes), 101 376 on 132 SMs, and the default 2^18 lanes
# are 2.59 such waves. Also --lanes 101376 (one such wave exactly) and --tr 300.
# 2. The megakernel with its path state parked in shared memory while it traverses:
# park1 (PATHREGEN_GLSL_DEFINES=PARK_PATH_STATE=1: throughput, radiance, pdf, rng,
# depth, flags, job and, during a shadow ray, the next segment's ray and the
# contribution, through relaxed shared atomics) and park2 (also the subgroup's counter
# sums), both built before RESIDENT_LANES, against resi --resident-lanes false. bench
# (512x512, 64 spp) on the three shared scenes, 1M rays a traversal set.
# Binaries: .gpu/binz/{resi,park1,park2}.gz.
#   bash scripts/gpu/wave10-run1.sh     carry: .gl, .gpu
# (--resident-lanes true|false is 3adbc25's flag; 60d3cb8 on take off|first-batch|every-batch.)
W=/tmp/w10; BINS="resi park1 park2"
. scripts/gpu/common.sh
gpu_setup
run() {  # $1: binary, $2: tag, then bench flags
  local b=$1 tag=$2; shift 2
  timeout 80 $W/$b bench --shared $S --scenes cornell-box,sibenik,sponza-dabrovic --rays 1048576 --repeats 2 --time 0.3 "$@" --json $R/bench-$tag.json > $R/bench-$tag.md 2>&1
  echo "$tag rc $?" >> $OUT/ab.txt
  grep -E "^\| (cornell|sibenik|sponza)" $R/bench-$tag.md | cut -d'|' -f2,6,7,8,9,10,11,12,13 | sed "s/^/$tag |/" >> $OUT/ab.txt
  grep -E "Register Count" $R/bench-$tag.md | grep -E "regenerate|close" | sed -E 's/, Binary Size [0-9]+, Stack Size 0//' | sed "s/^/$tag /" >> $OUT/kernel-stats.txt
}
summary() {
  cat $OUT/kernel-stats.txt | cut -c1-160
  grep -h "resident_lanes\|max_dispatch_ms" $R/bench-resident-1.json | head -12
  echo "=== tag | scene | primary | diffuse | random | NO | PR | PR/NO | NO regen/close ms | PR regen/close ms"
  grep -v " rc " $OUT/ab.txt
  grep " rc " $OUT/ab.txt | tr '\n' ' '; echo
}
# Most wanted first; each run's results are packed at once, in case the call is cut.
for r in "resi every-1 --kernel-stats --resident-lanes false" "resi resident-1 --resident-lanes true" \
         "park1 park1-1 --kernel-stats" "resi every-2 --resident-lanes false" "resi resident-2 --resident-lanes true" \
         "resi resident-T300 --resident-lanes true --tr 300" "resi every-L101376 --resident-lanes false --lanes 101376" \
         "park2 park2-1 --kernel-stats"; do
  run $r; gpu_pack; summary > $OUT/summary.txt
done
cat $OUT/summary.txt
