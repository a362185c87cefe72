#!/usr/bin/env bash
#SBATCH --job-name=stoft-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
# Merges the N shard directories WORK/shard-1..N of one sweep into OUT (`stoft merge`), queued by
# sweep-slurm.sh to start after every array task succeeded:
#   sbatch --dependency=afterok:ARRAY_JOB_ID sweep-merge.sbatch WORK N OUT
set -euo pipefail
work=$1 shards=$2 out=$3
dirs=()
for i in $(seq 1 "$shards"); do dirs+=("$work/shard-$i"); done
exec "${STOFT:-stoft}" merge "${dirs[@]}" --out "$out"
