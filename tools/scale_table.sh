#!/usr/bin/env bash
# Issue 11's table, measured as a user runs the commands: `check`, `derive --format json`
# and `analyze` (default study) of N-mass chains written by tools/chain_model.py, release
# build, wall time and peak memory from /usr/bin/time, output size from du.
# Usage: tools/scale_table.sh [N ...]   (default 100 300 1000 2000; analyze only up to 1000)
# Prints a Markdown table on stdout; the models and outputs go to a temporary directory,
# deleted at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(100 300 1000 2000)
cargo build --release --quiet
bin=$PWD/target/release/symdyn
scratch=$(mktemp -d /tmp/symdyn-scale.XXXXXX)
trap 'rm -rf "$scratch"' EXIT

# "<seconds> s, <MB> MB" of one command; its stdout goes to $2.
measure() {
    local out=$1
    shift
    /usr/bin/time -f "%e %M" -o "$scratch/time" "$@" > "$out" 2> "$scratch/stderr" ||
        { echo "failed: $* ($(tail -1 "$scratch/stderr"))" >&2; echo "failed"; return; }
    awk '{ printf "%.2f s, %.0f MB", $1, $2 / 1024 }' "$scratch/time"
}

size_of() { du -sh "$1" | cut -f1; }

echo "| N | \`check\` | \`derive --format json\` (JSON size) | \`analyze\` (output size) |"
echo "|---|---|---|---|"
for n in "${sizes[@]}"; do
    model=$scratch/chain$n.sdm
    python3 tools/chain_model.py "$n" > "$model"
    check=$(measure /dev/null "$bin" check "$model")
    derive=$(measure "$scratch/d.json" "$bin" derive "$model" --format json)
    derive="$derive ($(size_of "$scratch/d.json"))"
    analyze="–"
    if [ "$n" -le 1000 ]; then
        rm -rf "$scratch/report"
        analyze=$(measure /dev/null "$bin" analyze "$model" --out "$scratch/report" -q)
        [ "$analyze" = failed ] || analyze="$analyze ($(size_of "$scratch/report"))"
    fi
    echo "| $n | $check | $derive | $analyze |"
done
