#!/usr/bin/env bash
#SBATCH --job-name=stoft-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=04:00:00
# One shard of a `stoft sweep` per task of a Slurm array 1-N: task I runs --shard I/N into
# WORK/shard-I, with --jobs the task's CPUs. Submitted by sweep-slurm.sh (which also queues the
# merge); by hand:
#   sbatch --array=1-N sweep-array.sbatch WORK N SWEEP_ARGS...
# STOFT names the binary (default: stoft on PATH).
set -euo pipefail
work=$1 shards=$2
shift 2
i=${SLURM_ARRAY_TASK_ID:?run as an array job (sbatch --array=1-N)}
mkdir -p "$work"
exec "${STOFT:-stoft}" sweep "$@" --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "$i/$shards" \
  --out "$work/shard-$i"
