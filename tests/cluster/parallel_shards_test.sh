#!/usr/bin/env bash
# ctest: a small grid sweep run as 3 shards through GNU parallel (scripts/cluster/
# sweep-parallel.sh) merges into the unsharded run's files byte for byte (run.json aside: it
# lists the commands). Arguments: the stoft binary, the recipe, a scratch folder.
set -euo pipefail
stoft=$1 recipe=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
args=(--grid angle=0,30 --grid limits.v_max=4,6 --trials 2 --planners stoft --seed 3)
"$stoft" sweep "${args[@]}" --jobs 1 --out "$work/whole" > /dev/null
"$recipe" -n 3 -o "$work/merged" -s "$stoft" -- "${args[@]}" > /dev/null
status=0
count=0
for f in "$work/whole"/*; do
  name=$(basename "$f")
  [ "$name" = run.json ] && continue
  count=$((count + 1))
  if ! cmp -s "$f" "$work/merged/$name"; then
    echo "FAIL: $name differs between the unsharded sweep and the 3 merged shards" >&2
    status=1
  fi
done
[ -f "$work/merged.shards/shard-3/trials.csv" ] || { echo "FAIL: no third shard" >&2; status=1; }
# Every shard ran a part: 8 episodes over 3 shards (3 + 3 + 2 rows and a header each).
rows=$(cat "$work"/merged.shards/shard-*/trials.csv | grep -vc '^index,')
[ "$rows" = 8 ] || { echo "FAIL: the shards hold $rows episodes, not 8" >&2; status=1; }
[ "$count" -ge 6 ] || { echo "FAIL: only $count files compared" >&2; status=1; }
[ $status = 0 ] && echo "ok: $count files identical after merging 3 shards run by GNU parallel"
exit $status
