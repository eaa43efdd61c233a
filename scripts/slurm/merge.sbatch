#!/usr/bin/env bash
# Joins the shards of a campaign into its report, once they are done:
#
#   sbatch --dependency=afterok:ARRAY_JOB merge.sbatch REPORT SHARD_DIR...
#
# Runs `auv campaign merge SHARD_DIR... --out REPORT` (report.json, report.txt, plots, results/,
# failures/ in REPORT). Exits 1 naming the runs without a result, 2 for folders of different
# campaigns. AUV names the executable (default: `auv` on PATH).
#SBATCH --job-name=auv-campaign-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
if [ $# -lt 2 ]; then
    echo "usage: sbatch merge.sbatch REPORT SHARD_DIR..." >&2
    exit 2
fi
report=$1
shift
exec "${AUV:-auv}" campaign merge "$@" --out "$report"
