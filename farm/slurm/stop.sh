#!/usr/bin/env bash
# Stops what farm/slurm/start.sh started: slurmd, slurmctld (cancelling
# their jobs) and munged. Safe to run when some or none of them run.
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
export SLURM_CONF="$here/slurm.conf"

# Ends the process whose pid is in file $1, waiting up to 10 s.
stop_pid_file() {
    local pid
    pid="$(cat "$1" 2>/dev/null)" || return 0
    [ -n "$pid" ] && kill "$pid" 2>/dev/null || return 0
    for _ in $(seq 100); do
        kill -0 "$pid" 2>/dev/null || return 0
        sleep 0.1
    done
    kill -9 "$pid" 2>/dev/null || true
}

if command -v scancel >/dev/null; then
    timeout 10 scancel --user "$(id -un)" 2>/dev/null || true
fi
stop_pid_file /run/imp4-slurm/slurmd.pid
stop_pid_file /run/imp4-slurm/slurmctld.pid
stop_pid_file /run/munge/munged.pid
rm -f /run/imp4-slurm/*.pid
echo "Slurm stopped"
