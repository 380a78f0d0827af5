#!/bin/bash
# The measurements of docs/results/*/filter.md (issue #12): the joint bilateral filter's
# RMSE raw vs filtered at 1, 4, 16, 64 spp on three scenes with a sweep of its
# settings, its GPU time at 512x512 and 1920x1080, and the overhead of preview frames.
#
#   scripts/filter-study.sh [BIN] [OUT] [SHARED] [STUDY]
#
# BIN the pathregen binary (target/release/pathregen), OUT the folder for the results
# (out/filter-study), SHARED the shared folder (../shared: the Cornell box reference),
# STUDY a folder with ceiling-lamp.gltf, cove.gltf and their reference halves
# ceiling-lamp-a.exr, ceiling-lamp-b.exr, cove-a.exr, cove-b.exr (scenes/study and
# scenes/study/reference of the study issue). A scene whose files are missing is
# skipped with a notice. REF_SPP (1024) sets the samples of each half of the checker
# box's own reference. Works the same on lavapipe and on a GPU.
set -u
B=$(realpath "${1:-target/release/pathregen}")
HERE=$(realpath "$(dirname "$0")")
OUT=${2:-out/filter-study}
S=$(realpath "${3:-../shared}")
ST=$(realpath "${4:-scenes/study}")
mkdir -p "$OUT" && cd "$OUT" || exit 1
"$B" devices > devices.txt 2>&1
cat devices.txt

study() { # NAME TIMING ARGS...
    name=$1; timing=$2; shift 2
    "$B" filter-study "$@" --name "$name" --sweep --timing "$timing" --json "filter-$name.json" \
        > "filter-$name.md" 2> "filter-$name.err" || { echo "$name failed:"; tail -3 "filter-$name.err"; }
}
if [ -f "$S/reference/cornell-box/cornell-box-16k.exr" ]; then
    study cornell-box 512x512,1920x1080 --reference "$S/reference/cornell-box/cornell-box-16k.exr" \
        --reference-rmse 0.0014
else echo "notice: no $S/reference/cornell-box: skipping the Cornell box"; fi
for sc in ceiling-lamp cove; do
    if [ -f "$ST/$sc.gltf" ] && [ -f "$ST/$sc-a.exr" ] && [ -f "$ST/$sc-b.exr" ]; then
        study "$sc" "" "$ST/$sc.gltf" --reference "$ST/$sc-a.exr" --reference "$ST/$sc-b.exr"
    else echo "notice: no $ST/$sc.gltf or its references: skipping $sc"; fi
done

# The checker box (scenes/checker-box.gltf: albedo detail on flat walls, where
# demodulation matters) has no outside reference: two independent halves by pathregen
# itself (seeds 101, 102; PR is unbiased, tests/render_reference.rs), made once.
CB=$HERE/../scenes/checker-box.gltf; REF_SPP=${REF_SPP:-1024}
for h in a:101 b:102; do
    [ -f "checker-box-${h%%:*}.exr" ] || "$B" render "$CB" --spp "$REF_SPP" --seed "${h##*:}" --no-png \
        -o "checker-box-${h%%:*}.exr" > "checker-box-${h%%:*}.txt" 2>&1
done
study checker-box "" "$CB" --reference checker-box-a.exr --reference checker-box-b.exr

# Preview overhead on the Cornell box at 256x256, twice each, interleaved: the same spp
# with and without previews (wall time), and the same time (spp reached). That the
# images are bit-identical at equal spp is tests/filter.rs's.
: > previews.txt
for run in 1 2; do
    for p in none frames; do
        flags=(); [ $p = frames ] && flags=(--preview-dir "frames-$run")
        "$B" render --spp 64 --no-png -o "spp-$p-$run.exr" "${flags[@]}" > "spp-$p-$run.txt" 2>&1
        echo "spp 64, previews $p, run $run: $(grep -E 'wall time' "spp-$p-$run.txt") $(grep previews: "spp-$p-$run.txt")" >> previews.txt
        "$B" render --time 30 --no-png -o "time-$p-$run.exr" "${flags[@]/frames-$run/frames-t$run}" > "time-$p-$run.txt" 2>&1
        echo "time 30 s, previews $p, run $run: $(grep 'samples per pixel' "time-$p-$run.txt") $(grep previews: "time-$p-$run.txt")" >> previews.txt
    done
done
rm -f spp-*.exr time-*.exr
for f in filter-*.md; do cat "$f"; done
cat previews.txt
