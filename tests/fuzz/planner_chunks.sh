#!/usr/bin/env bash
# The long planner fuzz in seeded chunks run one after another (each bounded in time), their
# counts summed: tests/fuzz/planner_chunks.sh FIRST_SEED CHUNKS [COUNT_PER_CHUNK] [OUT_DIR]
# writes OUT_DIR/chunk-SEED.json per chunk and prints the totals (exit 1 if a count that must
# be zero is not). Every chunk is `stoft_fuzz planner --count N --seed S`, so any chunk can be
# re-run alone.
set -euo pipefail
first=${1:?first seed}; chunks=${2:?number of chunks}; count=${3:-50000}
out=${4:-build/fuzz-planner}
fuzz=${STOFT_FUZZ:-build/bin/stoft_fuzz}
mkdir -p "$out"
for ((k = 0; k < chunks; ++k)); do
  seed=$((first + k))
  nice -n 10 timeout 3600 "$fuzz" planner --count "$count" --seed "$seed" > "$out/chunk-$seed.json" || true
done
python3 - "$out" <<'PY'
import glob, json, sys
zero = ["exceptions", "non_finite_ok", "non_finite_infeasible", "non_finite_failed",
        "contradicted", "check_not_conservative", "over_time", "over_time_cpu"]
total, worst = {}, {}
for path in sorted(glob.glob(sys.argv[1] + "/chunk-*.json")):
    d = json.load(open(path))
    for k, v in d.items():
        if k.startswith("worst"):
            worst[k] = max(worst.get(k, 0.0), v)
        elif isinstance(v, int) and k != "seed" and k != "check_samples_per_piece":
            total[k] = total.get(k, 0) + v
print(json.dumps({**total, **worst}, indent=2, sort_keys=True))
sys.exit(1 if any(total.get(k, 0) for k in zero) else 0)
PY
