#!/bin/bash
# Queues a frame on Slurm: an array of TASKS part renders, then the merge once all of
# them succeeded (afterok). Usage: TASKS=8 SPP=1024 OUT_DIR=$PWD/parts SCENE=s.gltf deploy/slurm/submit.sh
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
TASKS=${TASKS:-8}
array=$(sbatch --parsable --array=0-$(( TASKS - 1 )) --export=ALL "$here/render-array.sbatch")
sbatch --parsable --dependency=afterok:"${array%%;*}" --export=ALL "$here/merge.sbatch"
