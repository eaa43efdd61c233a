#!/usr/bin/env bash
# One shard of a campaign, as a task of a Slurm job array:
#
#   sbatch --array=0-3 --cpus-per-task=2 campaign.sbatch CAMPAIGN.toml OUT [auv campaign args]
#
# Each task runs `auv campaign CAMPAIGN.toml --out OUT ARGS` with its CPUs as `--jobs`; OUT may
# be shared by all tasks. The shard is the task's: with SHARDS unset, `auv` reads it from the
# array's environment (task id - lowest id, of the task count). With SHARDS=N exported, the task
# is shard SLURM_ARRAY_TASK_ID of N whatever the array, so one shard can be flown again alone:
# `SHARDS=4 sbatch --array=2 campaign.sbatch ...` (a rerun skips the runs already done).
# AUV names the executable (default: `auv` on PATH). `submit.sh` submits the array and the merge.
#SBATCH --job-name=auv-campaign
set -euo pipefail
if [ $# -lt 2 ]; then
    echo "usage: sbatch --array=0-N campaign.sbatch CAMPAIGN.toml OUT [auv campaign args]" >&2
    exit 2
fi
campaign=$1 out=$2
shift 2
jobs=${SLURM_CPUS_PER_TASK:-${SLURM_CPUS_ON_NODE:-1}}
shard=()
if [ -n "${SHARDS:-}" ]; then
    shard=(--shard "${SLURM_ARRAY_TASK_ID:?not a job array task}/$SHARDS")
fi
exec "${AUV:-auv}" campaign "$campaign" --out "$out" --jobs "$jobs" "${shard[@]}" "$@"
