#!/usr/bin/env bash
# Joins the N shards PREFIX.0.ptc ... PREFIX.(N-1).ptc into OUTPUT, once the array is done:
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID ptmerge.sbatch N PREFIX OUTPUT
#
# (afterok: the merge runs only when every task succeeded; ptmerge itself refuses a missing,
# repeated or foreign shard and writes nothing.) UMBRA names the umbra program.
#SBATCH --job-name=ptmerge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail
if [ $# -ne 3 ]; then
    echo "usage: sbatch --dependency=afterok:JOB $0 N PREFIX OUTPUT" >&2
    exit 2
fi
n=$1 prefix=$2 output=$3
shards=()
for ((k = 0; k < n; k++)); do
    shards+=("$prefix.$k.ptc")
done
exec "${UMBRA:-umbra}" ptmerge "${shards[@]}" -output "$output"
