#!/usr/bin/env bash
# One frame of a RIB file per task of a job array: the task id is the FrameBegin number.
#
#   sbatch --array=1-100 render-frames.sbatch scene.rib [more umbra render options...]
#
# Run it in the directory the RIB's relative file names are relative to (sbatch --chdir).
# A bake frame and the frame that reads its cloud need an order: submit the bake frames first
# and the others with --dependency=afterok:BAKE_JOB_ID. UMBRA names the umbra program.
#SBATCH --job-name=umbra-render
#SBATCH --ntasks=1
set -euo pipefail
if [ $# -lt 1 ] || [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
    echo "usage: sbatch --array=FIRST-LAST $0 FILE.rib [umbra render options...]" >&2
    exit 2
fi
rib=$1
shift
exec "${UMBRA:-umbra}" render -progress 0 "$@" -frame "$SLURM_ARRAY_TASK_ID" "$rib"
