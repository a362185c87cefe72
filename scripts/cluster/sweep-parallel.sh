#!/usr/bin/env bash
# A `stoft sweep` run as N shards through GNU parallel, then merged: the merged directory is
# byte for byte the unsharded sweep's (run.json aside, which lists the shards' commands).
#
#   scripts/cluster/sweep-parallel.sh -n SHARDS -o OUT [-j THREADS] [-p PARALLEL] [-s STOFT] \
#       -- SWEEP_ARGS...
#
#   -n  shards (default 4); -o  the merged output directory (the shards go to OUT.shards/)
#   -j  threads per shard (stoft sweep --jobs, default 1); -p  shards at once (default: -n)
#   -s  the stoft binary (default: stoft on PATH)
# Extra GNU parallel options go in PARALLEL_OPTIONS (e.g. "--sshloginfile nodes.txt" to spread
# the shards over machines that share OUT's folder and have stoft at the same path).
set -euo pipefail
shards=4 out="" threads=1 at_once="" stoft=stoft
usage() { sed -n '2,13p' "$0" >&2; exit 2; }
while getopts "n:o:j:p:s:h" opt; do
  case $opt in
    n) shards=$OPTARG ;; o) out=$OPTARG ;; j) threads=$OPTARG ;; p) at_once=$OPTARG ;;
    s) stoft=$OPTARG ;; *) usage ;;
  esac
done
shift $((OPTIND - 1))
[ "${1:-}" = "--" ] && shift
[ -n "$out" ] || usage
command -v parallel > /dev/null || { echo "sweep-parallel.sh: GNU parallel is not installed (apt-get install parallel)" >&2; exit 2; }
work="$out.shards"
mkdir -p "$work"
# GNU parallel runs its command through a shell: quote every word once here.
sweep=$(printf '%q ' "$stoft" sweep "$@")
# shellcheck disable=SC2086
parallel --halt now,fail=1 -j "${at_once:-$shards}" ${PARALLEL_OPTIONS:-} \
  "$sweep --jobs $threads --shard {}/$shards --out $(printf '%q' "$work")/shard-{}" \
  ::: $(seq 1 "$shards")
dirs=()
for i in $(seq 1 "$shards"); do dirs+=("$work/shard-$i"); done
"$stoft" merge "${dirs[@]}" --out "$out"
