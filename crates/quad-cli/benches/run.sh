#!/usr/bin/env bash
# Benchmark of `quad run`: a 10 s, 1 kHz scenario (10 001 rows) with all three
# outputs, wall time per run including process start. Builds the release
# binary once, then times N runs (default 20) with hyperfine when it is
# installed, else with a loop over `date +%s%N`. Prints the mean wall time.
#
#   crates/quad-cli/benches/run.sh [N]
#   QUAD_TIMINGS=1 crates/quad-cli/benches/run.sh   # also a per-phase breakdown
set -euo pipefail
cd "$(dirname "$0")/../../.."

runs="${1:-20}"
scenario=crates/quad-cli/benches/bench-10s.toml
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

cargo build --release --quiet -p quad-cli
quad=target/release/quad
cmd="$quad run $scenario --out $out --quiet"

$cmd # warm-up: page cache, output folder

if command -v hyperfine >/dev/null 2>&1; then
    hyperfine --warmup 3 --runs "$runs" --style basic "$cmd"
else
    total=0
    for _ in $(seq "$runs"); do
        start=$(date +%s%N)
        $cmd
        end=$(date +%s%N)
        total=$((total + end - start))
    done
    awk -v t="$total" -v n="$runs" 'BEGIN { printf "quad run %s: mean %.1f ms over %d runs\n", "'"$scenario"'", t / n / 1e6, n }'
fi

if [[ -n "${QUAD_TIMINGS:-}" ]]; then
    echo "per-phase breakdown (one run, hidden --timings flag):"
    $cmd --timings
fi
