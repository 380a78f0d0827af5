#!/bin/bash
# GPU measurements of the estimator issue (#8), one device call. Carried: .gl (loaders),
# .gpu (scenes, references, the baseline binary .gpu/bin/pathregen-base built from the
# commit before the change), target/release/pathregen. Writes $OUT/estimator.tgz and
# prints the tables last.
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
B=$PWD/target/release/pathregen; OLD=$PWD/.gpu/bin/pathregen-base; S=$PWD/.gpu
ST=$PWD/scenes/study
R=/tmp/est; mkdir -p $R; cd $R
if ! $B devices > devices.txt 2>&1; then export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json; $B devices > devices.txt 2>&1; fi
cat devices.txt; nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv > nvidia-smi.txt 2>&1
SIB="$S/scenes/sibenik/sibenik-lit.gltf --camera-pos=-17,-11,0 --camera-target=10,-9,0 --fov 70"
SPO="$S/scenes/sponza-dabrovic/sponza-dabrovic-skylight.gltf --camera-pos=-13,3,0 --camera-target=10,5,0 --fov 70"
# row LABEL BINARY ARGS...: paths, trace GPU ms, Mpaths/s, Mrays/s, longest dispatch, wall
row() { l=$1; b=$2; shift 2; $b render "$@" --no-png -o /tmp/x.exr > run.txt 2>&1; cat run.txt >> runs.log
  awk -v l="$l" '/paths completed/{p=$3} /gpu ms regeneration/{t+=$4} /gpu ms closing/{t+=$4} /Mrays/{m=$2} /longest/{d=$4} /wall time/{w=$3}
  END{printf "| %s | %d | %.1f | %.1f | %.0f | %s | %s |\n", l, p, t, p/(t*1e3), m, d, w}' run.txt | sed 's/(longest //' | tee -a paths.md; }
echo "| run | paths | trace ms | Mpaths/s | Mrays/s | longest dispatch ms | wall s |" > paths.md; echo "|---|---|---|---|---|---|---|" >> paths.md
( time $B render -o default.exr > default.txt 2>&1 ) 2>> default.txt
for sc in cornell sibenik sponza; do
  case $sc in cornell) A="";; sibenik) A="$SIB";; sponza) A="$SPO";; esac
  $B render $A --width 64 --height 64 --spp 1 --no-png -o /tmp/w.exr > /dev/null 2>&1   # warm caches
  row "$sc old NO (16 passes)" $OLD $A --width 512 --height 512 --mode no --spp 16
  row "$sc new NO 16 spp" $B $A --width 512 --height 512 --mode no --spp 16
  row "$sc old PR reuse (4 passes)" $OLD $A --width 512 --height 512 --spp 4
  row "$sc new PR reuse (one shading point)" $B $A --width 512 --height 512 --reuse-primary --spp 120
  row "$sc old PR --regen-camera (4 passes)" $OLD $A --width 512 --height 512 --regen-camera --spp 4
  row "$sc new PR pool 128 spp" $B $A --width 512 --height 512 --spp 128
done
$B table1 --shared $S --json table1.json --markdown table1.md > /dev/null 2> table1.err
$B study --reference $S/reference/cornell-box/cornell-box-16k.exr --reference-rmse 0.0014 --min-time 0.02 --max-time 0.64 --json study-cornell-box.json > study-cornell-box.md 2> study-cornell-box.err
for s in cove bright-room ceiling-lamp; do [ -f $ST/reference/$s-b.exr ] || continue
  $B study $ST/$s.gltf --reference $ST/reference/$s-a.exr --reference $ST/reference/$s-b.exr --min-time 0.02 --max-time 0.64 --json study-$s.json > study-$s.md 2> study-$s.err; done
tar czf $OUT/estimator.tgz -C /tmp est
grep -E "wall|longest|samples" default.txt; cat paths.md; grep "^|" table1.md | cut -c1-200; for f in study-*.md; do echo $f; head -8 $f; done
