#!/usr/bin/env bash
# Starts the one-node Slurm cluster of slurm.conf on this machine, as root:
# installs slurm-wlm and munge when missing (Debian, Ubuntu), starts munged,
# slurmctld and slurmd, and waits until sinfo shows the node idle.
# Then, in the shell that submits jobs:
#     export SLURM_CONF=$PWD/farm/slurm/slurm.conf
# farm/slurm/stop.sh stops it all; on a failure here, this script does.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
export SLURM_CONF="$here/slurm.conf"
# How long the node may take to come up.
wait_s="${IMP4_SLURM_WAIT_S:-60}"

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y --no-install-recommends slurm-wlm munge \
        || { apt-get update && apt-get install -y --no-install-recommends slurm-wlm munge; }
fi

failed() {
    echo "error: the Slurm cluster did not start; its logs:" >&2
    tail -n 30 /var/log/imp4-slurm/*.log /var/log/munge/munged.log >&2 2>/dev/null || true
    "$here/stop.sh" >&2 || true
}
trap failed ERR

mkdir -p /var/spool/imp4-slurm/ctld /var/spool/imp4-slurm/d /var/log/imp4-slurm \
    /run/imp4-slurm /run/munge /var/log/munge /var/lib/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge
if [ ! -s /etc/munge/munge.key ]; then
    mungekey --create --keyfile /etc/munge/munge.key
fi
chown munge:munge /etc/munge/munge.key
chmod 0400 /etc/munge/munge.key
if ! munge -n >/dev/null 2>&1; then
    runuser -u munge -- munged
fi
munge -n | unmunge >/dev/null

slurmctld -f "$SLURM_CONF"
# The node is named localhost, whatever the machine's host name.
slurmd -f "$SLURM_CONF" -N localhost

for _ in $(seq "$wait_s"); do
    state="$(sinfo -h -n localhost -o %t 2>/dev/null || true)"
    if [ "$state" = idle ]; then
        echo "Slurm is up: node localhost idle (SLURM_CONF=$SLURM_CONF)"
        exit 0
    fi
    sleep 1
done
echo "error: the node is not idle after ${wait_s} s (sinfo says: ${state:-nothing})" >&2
false
