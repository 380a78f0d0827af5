#!/bin/bash
# Runs the Slurm array of deploy/slurm on this machine without Slurm: each task of
# TASKS gets the environment Slurm would give it (SLURM_ARRAY_TASK_ID, _COUNT, _MIN),
# PARALLEL at a time, then the merge. For tests and for machines without a scheduler.
#   TASKS=4 PARALLEL=2 SPP=64 OUT_DIR=/tmp/parts deploy/run-array-locally.sh
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
TASKS=${TASKS:-4}
PARALLEL=${PARALLEL:-2}
export SLURM_ARRAY_TASK_COUNT=$TASKS SLURM_ARRAY_TASK_MIN=0
seq 0 $(( TASKS - 1 )) | xargs -P "$PARALLEL" -I{} env SLURM_ARRAY_TASK_ID={} bash "$here/slurm/render-array.sbatch"
bash "$here/slurm/merge.sbatch"
