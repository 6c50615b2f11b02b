#!/bin/bash
# Once every task of frames.sbatch is done: the frames as an H.264 video
# at 30 frames a second, tiger.mp4, which every player plays.
set -euo pipefail
ffmpeg -loglevel error -framerate 30 -i frames/tiger-%04d.png \
    -c:v libx264 -crf 18 -pix_fmt yuv420p -movflags +faststart tiger.mp4
