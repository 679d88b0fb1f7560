#!/usr/bin/env bash
# Memory of `quad run` against the length of the run (issue 28, item 10):
# the peak resident memory (VmHWM, printed by the hidden --timings flag) of
# the 1 kHz benchmark scenario flown for 10, 100 and 1000 s of simulated
# time. With `--format summary` no log is kept, so the peak stays flat;
# with `--format csv` the log grows a chunk (4096 rows) at a time, with
# the rows logged, never reserved for the whole run up front.
#
#   crates/quad-cli/benches/memory.sh            # release build
#   QUAD=target/debug/quad crates/quad-cli/benches/memory.sh
set -euo pipefail
cd "$(dirname "$0")/../../.."

if [[ -z "${QUAD:-}" ]]; then
    cargo build --release --quiet -p quad-cli
    QUAD=target/release/quad
fi
scenario=crates/quad-cli/benches/bench-10s.toml
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

peak() { # FORMAT DURATION
    "$QUAD" run "$scenario" --out "$out/$1-$2" --quiet --timings --format "$1" \
        --set "sim.duration=$2" --set 'mission[2].duration=1e6' 2>&1 >/dev/null |
        awk '/peak memory/ { print $(NF-1) }'
}

printf '%-8s %10s %10s %10s\n' format 10s 100s 1000s
for format in summary csv; do
    printf '%-8s' "$format"
    for duration in 10 100 1000; do
        printf ' %8s MB' "$(peak "$format" "$duration")"
    done
    printf '\n'
done
