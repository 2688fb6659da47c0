# Sourced by the check scripts (`source scripts/lib/private_domain.sh NAME` from the repo's root):
# a private iceoryx2 domain and state folder for the script's processes, so that it never meets
# another run's daemons — prefix `assist_NAME_<pid>_`, root and state in a temporary folder `$tmp`
# — and a cleanup on exit: every process in `$pids` stopped, then the script's `on_exit` hook if it
# defines one (given the exit status), then the folder and the domain's shared-memory files removed.

tmp=$(mktemp -d)
export ASSIST_IOX2_PREFIX="assist_$1_$$_" ASSIST_IOX2_ROOT="$tmp/iox2" ASSIST_STATE_DIR="$tmp/state"
pids=""

# Stops (SIGTERM) and reaps every process in `$pids`, then empties it.
stop_pids() {
    for p in $pids; do kill "$p" 2>/dev/null || true; wait "$p" 2>/dev/null || true; done
    pids=""
}

private_domain_cleanup() {
    local status=$?
    stop_pids
    if declare -F on_exit > /dev/null; then on_exit "$status" || true; fi
    rm -rf "$tmp"
    rm -f /dev/shm/"$ASSIST_IOX2_PREFIX"* 2>/dev/null || true
}
trap private_domain_cleanup EXIT
