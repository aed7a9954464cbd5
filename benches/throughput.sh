#!/usr/bin/env bash
# Throughput on objects/: objects per second with and without the robot at --jobs 1 and 2
# (median wall time of RUNS runs each, default 3), and the per-object cost of everything
# that is not evaluation: at --jobs 1, wall time minus the sum of the rows' total_ms (start-up,
# listing, hashing, the journal, the whole-run files), as a share of that sum.
#   benches/throughput.sh            # after cargo build --release
set -euo pipefail
cd "$(dirname "$0")/.."
cutsim=target/release/cutsim
runs=${RUNS:-3}
objects=(objects/*.obj)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

median() { sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}'; }
sum_total_ms() { grep -o '"total_ms": [-+0-9.eE]*' "$1" | awk '{s += $2} END {printf "%.1f", s}'; }

printf '| stage | --jobs | median wall [s] | objects/s | overhead beyond evaluation |\n|---|---|---|---|---|\n'
for robot in "" "--no-robot"; do
    for jobs in 1 2; do
        walls=() overheads=()
        for _ in $(seq "$runs"); do
            start=$(date +%s.%N)
            "$cutsim" eval "${objects[@]}" $robot --jobs "$jobs" --quiet --out "$out" 2>/dev/null
            end=$(date +%s.%N)
            wall=$(echo "$end - $start" | bc -l)
            walls+=("$wall")
            eval_s=$(echo "$(sum_total_ms "$out/metrics.json") / 1000" | bc -l)
            overheads+=("$(echo "($wall - $eval_s) / $eval_s * 100" | bc -l)")
        done
        wall=$(printf '%s\n' "${walls[@]}" | median)
        rate=$(echo "${#objects[@]} / $wall" | bc -l)
        overhead="–"
        if [ "$jobs" = 1 ]; then
            overhead=$(printf '%.1f %%' "$(printf '%s\n' "${overheads[@]}" | median)")
        fi
        printf '| %s | %s | %.2f | %.1f | %s |\n' "${robot:-robot}" "$jobs" "$wall" "$rate" "$overhead"
    done
done
