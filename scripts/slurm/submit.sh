#!/usr/bin/env bash
# Submits ptfilter as an N-task job array and the merge that waits for it; prints both job ids.
#
#   scripts/slurm/submit.sh N PREFIX OUTPUT ptfilter-options... sources...
#
# Extra sbatch options (a partition, a time limit) go in SBATCH_OPTIONS. Every file name must
# be on a file system that all nodes share. TASKS=K (or a list, 1,3) submits only those tasks
# again, with a new merge, after a task failed (cancel the old merge, which never runs).
set -euo pipefail
if [ $# -lt 4 ]; then
    echo "usage: $0 N PREFIX OUTPUT ptfilter-options... sources..." >&2
    exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
n=$1 prefix=$2 output=$3
shift 3
# shellcheck disable=SC2086
array=$(sbatch --parsable ${SBATCH_OPTIONS:-} --array="${TASKS:-0-$((n - 1))}" \
    "$here/ptfilter-shard.sbatch" "$n" "$prefix" "$@")
array=${array%%;*}
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_OPTIONS:-} --dependency="afterok:$array" \
    "$here/ptmerge.sbatch" "$n" "$prefix" "$output")
echo "array $array merge ${merge%%;*}"
