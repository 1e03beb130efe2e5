#!/usr/bin/env bash
# Stop the Slurm daemons that tools/slurm/local-up.sh started, by the process ids it wrote:
#   tools/slurm/local-down.sh PIDFILE
set -u
[ -f "${1:-}" ] || exit 0
while read -r pid; do
    [ -n "$pid" ] && kill "$pid" 2>/dev/null
done < "$1"
rm -f "$1"
