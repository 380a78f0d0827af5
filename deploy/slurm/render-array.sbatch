#!/bin/bash
# One part of a frame per Slurm array task: task ID of N renders samples
# [ID*SPP/N, (ID+1)*SPP/N) of every pixel (pathregen render --sample-range), so the
# parts tile 0..SPP exactly; deploy/slurm/merge.sbatch then merges them.
#
#   sbatch --array=0-7 --export=ALL,SCENE=scene.gltf,SPP=1024,OUT_DIR=$PWD/parts deploy/slurm/render-array.sbatch
#
# or deploy/slurm/submit.sh, which also queues the merge after the array.
#SBATCH --job-name=pathregen-part
#SBATCH --gres=gpu:1
#SBATCH --cpus-per-task=2
#SBATCH --output=pathregen-part-%A_%a.log
set -euo pipefail
: "${SPP:?set SPP, the samples per pixel of the frame}"
: "${OUT_DIR:?set OUT_DIR, a folder every task and the merge can reach}"
PATHREGEN=${PATHREGEN:-pathregen}
WIDTH=${WIDTH:-1920}
HEIGHT=${HEIGHT:-1080}
SEED=${SEED:-0}
N=${SLURM_ARRAY_TASK_COUNT:?run as an array job (sbatch --array=0-N)}
ID=${SLURM_ARRAY_TASK_ID:?run as an array job}
# Task IDs may not start at 0 (--array=1-8): number them from the array's minimum.
ID=$(( ID - ${SLURM_ARRAY_TASK_MIN:-0} ))
A=$(( ID * SPP / N ))
B=$(( (ID + 1) * SPP / N ))
if [ "$B" -le "$A" ]; then
  echo "task $ID of $N: no samples (SPP $SPP < $N tasks)"; exit 0
fi
mkdir -p "$OUT_DIR"
# shellcheck disable=SC2086
exec "$PATHREGEN" render ${SCENE:+"$SCENE"} ${RENDER_FLAGS:-} --width "$WIDTH" --height "$HEIGHT" \
  --seed "$SEED" --sample-range "$A..$B" -o "$OUT_DIR/part-$(printf %05d "$ID").exr"
