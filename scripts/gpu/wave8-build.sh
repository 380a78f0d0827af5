#!/bin/bash
# Builds the binaries of scripts/gpu/wave8-run1.sh into .gpu/binz/NAME.gz, from the
# project root of a checkout of 289879e (the experiments' defines are gone since
# d4e7873): old (c9a0d55, in a git worktree with its own target folder), and base, pair,
# refill4, refill8 from the working tree with PATHREGEN_GLSL_DEFINES. About 15 min on 2
# cores.
set -euo pipefail
root=$PWD
mkdir -p .gpu/binz
build() {  # name, defines, source folder, target folder
  (cd "$3" && PATHREGEN_GLSL_DEFINES="$2" CARGO_TARGET_DIR="$4" cargo build --release --quiet)
  gzip -c "$4/release/pathregen" > "$root/.gpu/binz/$1.gz"
  echo "built $1 (${2:-default})"
}
if [ ! -d /tmp/wave8-old ]; then
  git worktree add --detach /tmp/wave8-old c9a0d55 > /dev/null
  cp -r .shaderc /tmp/wave8-old/
fi
build old "" /tmp/wave8-old /tmp/wave8-old-target
for v in "pair PAIRED_SHADOW_RAYS" "refill4 MEGAKERNEL_REFILL=4" "refill8 MEGAKERNEL_REFILL=8" "base "; do
  set -- $v
  build "$1" "${2:-}" "$root" "$root/target"
done
ls -la .gpu/binz
