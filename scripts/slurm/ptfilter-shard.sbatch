#!/usr/bin/env bash
# One task of a job array: ptfilter on slice SLURM_ARRAY_TASK_ID of N of the receivers.
#
#   sbatch --array=0-$((N-1)) ptfilter-shard.sbatch N PREFIX ptfilter-options... sources...
#
# writes PREFIX.K.ptc (a shard, for ptmerge.sbatch). Re-running one failed task K is
#   sbatch --array=K ptfilter-shard.sbatch N PREFIX (the same options)
# The environment variable UMBRA names the umbra program (default: umbra on the PATH). Each task
# uses the CPUs Slurm gives it (SLURM_CPUS_PER_TASK: sbatch --cpus-per-task=8 for 8 threads).
#SBATCH --job-name=ptfilter-shard
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail
if [ $# -lt 3 ] || [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
    echo "usage: sbatch --array=0-(N-1) $0 N PREFIX ptfilter-options... sources..." >&2
    exit 2
fi
n=$1 prefix=$2
shift 2
k=$SLURM_ARRAY_TASK_ID
out="$prefix.$k.ptc"
# A task killed mid-run leaves only a temporary file (ptfilter writes under a temporary name
# and renames at the end); an earlier attempt's is removed here.
rm -f "$(dirname "$out")/.$(basename "$out").tmp."*
exec "${UMBRA:-umbra}" ptfilter -progress 0 -threads "${SLURM_CPUS_PER_TASK:-0}" "$@" \
    -shard "$k/$n" -output "$out"
