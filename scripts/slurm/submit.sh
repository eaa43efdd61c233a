#!/usr/bin/env bash
# Flies a campaign on a Slurm cluster as a job array of SHARDS shards, then merges them:
#
#   scripts/slurm/submit.sh CAMPAIGN.toml OUT SHARDS [auv campaign args, e.g. --in-process]
#
# The shards write into OUT/shards (one folder shared by all), the report lands in OUT/report
# (by a merge job that starts once every task has succeeded: afterok), each job's output in
# OUT/slurm-JOB_TASK.out. Prints the array's job id, then the merge's. Environment: AUV, the
# executable the jobs run (default: `auv` on PATH; give an absolute path, it runs on the nodes);
# CPUS, the CPUs of each task and so its `--jobs` (default 1); SBATCH_ARGS, more sbatch options
# for both jobs (partition, time limit...). A task that failed flies again alone with
# `SHARDS=N sbatch --array=I scripts/slurm/campaign.sbatch CAMPAIGN.toml OUT/shards [args]`,
# and the merge, pending for good on the failed task, waits for that job instead:
# `scontrol update JobId=MERGE Dependency=afterok:NEW_JOB`.
set -euo pipefail
if [ $# -lt 3 ]; then
    echo "usage: $0 CAMPAIGN.toml OUT SHARDS [auv campaign args]" >&2
    exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
campaign=$1 out=$2 shards=$3
shift 3
mkdir -p "$out"
read -r -a extra <<<"${SBATCH_ARGS:-}"
export SHARDS=$shards AUV=${AUV:-auv}
array=$(sbatch --parsable "${extra[@]}" --array="0-$((shards - 1))" \
    --cpus-per-task="${CPUS:-1}" --output="$out/slurm-%A_%a.out" \
    "$here/campaign.sbatch" "$campaign" "$out/shards" "$@")
array=${array%%;*}
merge=$(sbatch --parsable "${extra[@]}" --dependency="afterok:$array" \
    --output="$out/slurm-%j.out" "$here/merge.sbatch" "$out/report" "$out/shards")
merge=${merge%%;*}
echo "campaign array job: $array"
echo "merge job: $merge"
