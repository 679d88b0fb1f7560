# Sourced by scripts/test: `step` announces a step with the time since the
# start, and a heartbeat prints a line every HEARTBEAT_SECONDS (default 50)
# naming the step still running, so that no stretch of the log is silent
# for a minute (cargo's --quiet builds, pip's wheel build, a long test).
# `heartbeat_stop` (also on exit) ends it.

start=${start:-$SECONDS}
heartbeat_file=$(mktemp)
elapsed() { printf '%dm%02ds' $(((SECONDS - start) / 60)) $(((SECONDS - start) % 60)); }
step() {
    printf '\n==> [%s] %s\n' "$(elapsed)" "$*"
    printf '%s\n%s\n' "$SECONDS" "$*" >"$heartbeat_file"
}
heartbeat() {
    local every=${HEARTBEAT_SECONDS:-50}
    while sleep "$every"; do
        [ -s "$heartbeat_file" ] || continue
        local since name
        { read -r since; read -r name; } <"$heartbeat_file" || continue
        printf '    ... [%s] still running (%ds in): %s\n' "$(elapsed)" $((SECONDS - since)) "$name"
    done
}
heartbeat &
heartbeat_pid=$!
heartbeat_stop() {
    kill "$heartbeat_pid" 2>/dev/null || true
    wait "$heartbeat_pid" 2>/dev/null || true
    rm -f "$heartbeat_file"
}
trap heartbeat_stop EXIT
