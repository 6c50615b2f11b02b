#!/bin/bash
# One huge still split among the tasks of a Slurm job array: a 16384 x
# 16384 poster in a grid of 4 x 4 regions, one a task. Submit it from the
# folder the parts and logs go to, then join the parts:
#     sbatch regions.sbatch
#     imp4 join -o poster.png parts/part-*.png
#SBATCH --job-name=tiger-poster
#SBATCH --array=0-15
#SBATCH --cpus-per-task=2
#SBATCH --time=04:00:00
# Slurm does not make the folder of --output: the logs go to the folder
# sbatch runs in.
#SBATCH --output=%x_%A_%a.log

set -euo pipefail
SCENE="${SCENE:-examples/tiger.imp4}"
WIDTH="${WIDTH:-16384}"
HEIGHT="${HEIGHT:-16384}"
# The grid: GRID_COLUMNS x GRID_ROWS regions, as many as the array's tasks.
GRID_COLUMNS="${GRID_COLUMNS:-4}"
GRID_ROWS="${GRID_ROWS:-4}"

TASK="$SLURM_ARRAY_TASK_ID"
if [ "$TASK" -ge $((GRID_COLUMNS * GRID_ROWS)) ]; then
    echo "error: task $TASK is outside the $GRID_COLUMNS x $GRID_ROWS grid" >&2
    exit 2
fi
COLUMN=$((TASK % GRID_COLUMNS))
ROW=$((TASK / GRID_COLUMNS))
X=$((COLUMN * WIDTH / GRID_COLUMNS))
Y=$((ROW * HEIGHT / GRID_ROWS))
W=$(((COLUMN + 1) * WIDTH / GRID_COLUMNS - X))
H=$(((ROW + 1) * HEIGHT / GRID_ROWS - Y))
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
mkdir -p parts
# --backend cpu: every part is the same whichever node renders it (see
# frames.sbatch). --skip-existing: a resubmitted task leaves a part that
# is done as it is.
imp4c "$SCENE" --width "$WIDTH" --height "$HEIGHT" --backend cpu \
    --region "$X,$Y,$W,$H" --skip-existing \
    -o "parts/part-$(printf %04d "$TASK").png"
