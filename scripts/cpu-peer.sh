#!/bin/bash
# Issue #13's CPU goal: pathregen on lavapipe against Mitsuba 3 (llvm_ad_rgb) on the same
# CPU, as time to equal error on the shared Cornell box (256x256, against its 16k-spp
# reference, whose own RMSE 0.0014 is removed from every error).
#
#   scripts/cpu-peer.sh [BIN] [OUT] [SHARED]
#
# BIN the pathregen binary (target/release/pathregen), OUT the folder for the results
# (out/cpu-peer), SHARED the shared folder (../shared: the scene, the reference and the
# Mitsuba scripts). Needs `pip install mitsuba==3.9.1 drjit==1.5.0 numpy openexr` and a
# libLLVM >= 16 for the llvm variant (on Debian 12: `apt-get install libllvm19` and
# DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-19.so; with LLVM 16 drjit's kernels
# failed to compile in session 11). Run it on an otherwise idle machine: both
# renderers use every core.
#
# Each renderer's error follows RMSE^2 = V / N (N samples per pixel), so its time to an
# error e is (T / N) V / e^2: the ratio of two renderers' T V (seconds per sample per
# pixel times variance) is the ratio of their times to any equal error. Mitsuba's T is
# its steady-state pass time (its first pass compiles the kernel); pathregen's is the
# wall time of `study`'s renders at each budget.
set -u
B=$(realpath "${1:-target/release/pathregen}")
HERE=$(realpath "$(dirname "$0")")
OUT=${2:-out/cpu-peer}
S=$(realpath "${3:-../shared}")
SCENE=$S/scenes/cornell-box/cornell-box.gltf
REF=$S/reference/cornell-box/cornell-box-16k.exr
MI=$S/tools/mitsuba/cornell_ref.py
for f in "$SCENE" "$REF" "$MI"; do
    [ -f "$f" ] || { echo "cpu-peer: $f is missing"; exit 1; }
done
mkdir -p "$OUT" && cd "$OUT" || exit 1
{ nproc; grep -m1 "model name" /proc/cpuinfo; "$B" devices; } > machine.txt 2>&1

# Mitsuba: 64 and 256 spp in passes of 16 (the steady-state pass time is its speed).
for spp in 64 256; do
    python3 "$MI" --variant llvm_ad_rgb --scene mesh --spp $spp --pass-spp 16 --seed 7 \
        --out mitsuba-$spp.exr > mitsuba-$spp.txt 2>&1 || { echo "mitsuba failed:"; tail -3 mitsuba-$spp.txt; exit 1; }
    "$B" compare mitsuba-$spp.exr "$REF" > mitsuba-$spp-compare.txt 2>&1
done

# pathregen: NO, PR and the wavefront at their defaults, budgets 1 to 16 s.
"$B" study "$SCENE" --reference "$REF" --reference-rmse 0.0014 --setting no --setting pr \
    --setting wavefront --min-time 1 --max-time 16 --json study.json > study.md 2> study.err \
    || { echo "study failed:"; tail -3 study.err; exit 1; }

python3 "$HERE/cpu-peer-table.py" . > cpu-peer.md
cat cpu-peer.md
