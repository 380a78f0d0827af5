#!/bin/bash
# Merges the parts of deploy/slurm/render-array.sbatch into OUT_DIR/frame.exr (+ .png).
# pathregen merge refuses parts of other scenes or settings, overlaps and gaps.
#SBATCH --job-name=pathregen-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=pathregen-merge-%j.log
set -euo pipefail
: "${OUT_DIR:?set OUT_DIR, the folder holding the parts}"
PATHREGEN=${PATHREGEN:-pathregen}
exec "$PATHREGEN" merge "$OUT_DIR"/part-*.exr -o "$OUT_DIR/${FRAME:-frame.exr}" --png
