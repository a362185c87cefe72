#!/usr/bin/env bash
# Submits a `stoft sweep` to Slurm as an array of N shards (sweep-array.sbatch, one --shard I/N
# per task) and a merge job that starts when every task has succeeded (sweep-merge.sbatch,
# --dependency=afterok). Prints the two job ids. OUT must be on a folder every node sees.
#
#   scripts/cluster/sweep-slurm.sh -n SHARDS -o OUT [-c CPUS] [-s STOFT] [-a SBATCH_OPTIONS] \
#       -- SWEEP_ARGS...
#
#   -n  shards (default 8); -o  merged output directory (shards and logs in OUT.shards/)
#   -c  CPUs per shard (--cpus-per-task, the sweep's --jobs; default 2)
#   -s  the stoft binary, an absolute path the nodes can run (default: `command -v stoft`)
#   -a  extra sbatch options for both jobs (e.g. "--partition=short --account=lab")
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
shards=8 out="" cpus=2 stoft="" extra=""
usage() { sed -n '2,13p' "$0" >&2; exit 2; }
while getopts "n:o:c:s:a:h" opt; do
  case $opt in
    n) shards=$OPTARG ;; o) out=$OPTARG ;; c) cpus=$OPTARG ;; s) stoft=$OPTARG ;;
    a) extra=$OPTARG ;; *) usage ;;
  esac
done
shift $((OPTIND - 1))
[ "${1:-}" = "--" ] && shift
[ -n "$out" ] || usage
stoft=${stoft:-$(command -v stoft || true)}
[ -x "$stoft" ] || { echo "sweep-slurm.sh: no stoft binary (give -s PATH)" >&2; exit 2; }
out=$(realpath -m "$out")
work="$out.shards"
mkdir -p "$work"
# shellcheck disable=SC2086
array=$(STOFT=$stoft sbatch --parsable --export=ALL --array="1-$shards" --cpus-per-task="$cpus" \
  --output="$work/slurm-%A_%a.out" $extra "$here/sweep-array.sbatch" "$work" "$shards" "$@")
array=${array%%;*}
# shellcheck disable=SC2086
merge=$(STOFT=$stoft sbatch --parsable --export=ALL --dependency="afterok:$array" \
  --output="$work/slurm-merge-%j.out" $extra "$here/sweep-merge.sbatch" "$work" "$shards" "$out")
echo "array job $array ($shards shards), merge job ${merge%%;*} -> $out"
