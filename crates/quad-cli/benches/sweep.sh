#!/usr/bin/env bash
# Times `quad sweep` in release: RUNS runs (default 1000) of the shipped
# robustness sweep (the 10 s, 1 kHz Fig. 6 outer-loop scenario, tuned preset,
# wind, mass/inertia mismatch and noise), on 1 thread and on every core.
#
#   crates/quad-cli/benches/sweep.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")/../../.."
runs="${1:-1000}"
cargo build --release -p quad-cli --quiet
quad=target/release/quad
sweep=scenarios/sweeps/robustness.toml
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
cores="$(nproc)"
echo "quad sweep: $runs runs of $sweep, $cores cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
for threads in 1 "$cores"; do
    start=$(date +%s.%N)
    "$quad" sweep "$sweep" --runs "$runs" --threads "$threads" --out "$out/t$threads" --quiet
    end=$(date +%s.%N)
    wall=$(echo "$end - $start" | bc -l)
    printf '  %d thread(s): %.2f s wall, %.2f ms per run\n' "$threads" "$wall" "$(echo "$wall * 1000 / $runs" | bc -l)"
done
if cmp -s "$out/t1/runs.csv" "$out/t$cores/runs.csv"; then
    echo "  runs.csv identical on 1 and $cores threads"
else
    echo "  runs.csv DIFFERS between 1 and $cores threads" >&2
    exit 1
fi
