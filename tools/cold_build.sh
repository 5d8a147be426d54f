#!/usr/bin/env bash
# Cold builds, measured in one run on the same machine (issue 10, point 6):
#   1. syn alone, with default features, at the version in Cargo.lock (a throwaway crate);
#   2. the crate `generated` (the proc-macro's whole tree), dev profile, with
#      `[profile.dev.build-override] opt-level = 3` (the proc-macro's tree optimized);
#   3. the same with opt-level 0;
# then, for 2 and 3, the rebuild after `touch models/shallot_planter.sdm` (two expansions
# of `include_model!`, f64 and f32, plus compiling `generated`), median of 5.
# Each cold build has its own CARGO_TARGET_DIR under /tmp, deleted at the end.
# Usage: tools/cold_build.sh   (wall seconds on stdout)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
scratch=$(mktemp -d /tmp/symdyn-cold.XXXXXX)
trap 'rm -rf "$scratch"' EXIT

now() { date +%s.%N; }
seconds() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }

# 1. syn alone: the lock file pins syn and its dependencies to the versions `generated` uses.
mkdir -p "$scratch/syn-alone/src"
syn_version=$(awk '/^name = "syn"$/ { getline; if ($3 ~ /^"3\./) { gsub(/"/, "", $3); print $3 } }' Cargo.lock)
cat > "$scratch/syn-alone/Cargo.toml" <<TOML
[package]
name = "syn-alone"
version = "0.0.0"
edition = "2024"
publish = false

[dependencies]
syn = "=$syn_version"

[workspace]
TOML
: > "$scratch/syn-alone/src/lib.rs"
cp Cargo.lock "$scratch/syn-alone/"
t0=$(now)
(cd "$scratch/syn-alone" && CARGO_TARGET_DIR="$scratch/t-syn" cargo build --offline --quiet)
t1=$(now)
echo "cold build of syn $syn_version alone (default features): $(seconds "$t0" "$t1") s"

rebuild_median() {
    local times=()
    for _ in 1 2 3 4 5; do
        touch models/shallot_planter.sdm
        local a b
        a=$(now)
        CARGO_TARGET_DIR="$1" cargo build --offline --quiet -p generated "${@:2}"
        b=$(now)
        times+=("$(seconds "$a" "$b")")
    done
    printf '%s\n' "${times[@]}" | sort -n | sed -n 3p
}

# 2. and 3. `generated`, with and without opt-level 3 for the proc-macro's tree.
for level in 3 0; do
    args=(--config "profile.dev.build-override.opt-level=$level")
    dir="$scratch/t-generated-$level"
    t0=$(now)
    CARGO_TARGET_DIR="$dir" cargo build --offline --quiet -p generated "${args[@]}"
    t1=$(now)
    echo "cold build of generated, build-override opt-level $level: $(seconds "$t0" "$t1") s"
    echo "  rebuild after touching the model (median of 5): $(rebuild_median "$dir" "${args[@]}") s"
    rm -rf "$dir"
done
cd "$root"
