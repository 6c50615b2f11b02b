#!/bin/bash
# An animation's frames, split among the tasks of a Slurm job array:
# 600 frames, 10 a task. Submit it from the folder the frames and logs go to:
#     sbatch frames.sbatch
#SBATCH --job-name=tiger-turn
#SBATCH --array=0-59
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
# Slurm does not make the folder of --output, and a task whose log cannot
# be opened fails at once: the logs go to the folder sbatch runs in.
#SBATCH --output=%x_%A_%a.log

set -euo pipefail
# What to render. Each can be set in sbatch's environment, which Slurm
# passes on to the tasks (SCENE=... sbatch frames.sbatch).
SCENE="${SCENE:-examples/tiger_turn.imp4}"
FRAMES="${FRAMES:-600}"
PER_TASK="${PER_TASK:-10}"
WIDTH="${WIDTH:-1920}"
HEIGHT="${HEIGHT:-1080}"

# Task i renders frames i * PER_TASK to i * PER_TASK + PER_TASK - 1, so a
# task resubmitted alone (sbatch --array=7 frames.sbatch) renders the same
# frames as in the first run.
FIRST=$((SLURM_ARRAY_TASK_ID * PER_TASK))
LAST=$((FIRST + PER_TASK - 1))
if [ "$FIRST" -ge "$FRAMES" ]; then
    echo "error: task $SLURM_ARRAY_TASK_ID starts at frame $FIRST, after the last" >&2
    exit 2
fi
if [ "$LAST" -ge "$FRAMES" ]; then LAST=$((FRAMES - 1)); fi
# As many threads as the task has CPUs, not as the node has.
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
# --backend cpu: every frame is the same whichever node renders it. With
# auto, a node without a GPU renders on Mesa's lavapipe where it is
# installed, and its frames differ from the CPU's by 1/255 on a few pixels.
# --skip-existing: a task that was cancelled, pre-empted or failed, and
# is resubmitted, renders only the frames it had not finished.
imp4c "$SCENE" \
    --animate turn=0..360deg --frames "$FRAMES" --cyclic \
    --width "$WIDTH" --height "$HEIGHT" --backend cpu \
    --frame-range "$FIRST..$LAST" --skip-existing \
    -o frames/tiger-%04d.png
