#!/usr/bin/env bash
# The branch belief through the live pipeline (docs/BELIEF.md): for each branch of tree_pour, a
# synthesized Kinect recording along it (3 s at rest, 2 s per keyframe transition, 8 mm noise)
# replayed by the skeleton adapter (its default posture rate), the solver daemon on tree_pour, and
# `assistctl status --json` polled every 50 ms for the belief's onset and decision. No camera and
# no robot: the goals stay not valid (no ObjectPoses), only the belief is timed. Its own iceoryx2
# domain and state folder; writes docs/results/belief/live.md (or the file given as $1).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-docs/results/belief/live.md}"
source scripts/lib/private_domain.sh belieflive
on_exit() { target/release/assistctl cleanup > /dev/null 2>&1; }
{
    echo "# The branch belief through the live pipeline"
    echo
    echo "Written by \`scripts/belief_live.sh\` on $(date -u +%Y-%m-%d): the skeleton adapter replays a synthesized"
    echo "\`tree_pour\` recording along one branch (the motion starts at 3.0 s of the recording), the solver"
    echo "daemon follows the belief; times are seconds since the solver received the replay's first posture"
    echo "(the recording's time 0), from \`assistctl status\` polled every 50 ms (±0.05 s)."
    echo
    echo "| branch taken | onset seen s | decided s | branch decided | decided after the motion start s |"
    echo "|---|---|---|---|---|"
} > "$tmp/live.md"
for b in 0 1; do
    # Each branch from no run before (the first run's prior count would bias the second).
    rm -rf "$ASSIST_STATE_DIR"
    target/release/tcc-solver --calibration calibration synthesize --scenario tree_pour --branch "$b" \
        --hold-s 3 --out "$tmp/rec$b.json" 2> /dev/null
    target/release/tcc-solver --calibration calibration run --scenario tree_pour > "$tmp/solver$b.log" 2>&1 &
    solver=$!
    pids="$solver"
    # The solver's status answers once it has loaded (it solves the tree once for the targets).
    for _ in $(seq 50); do
        target/release/assistctl status --json 2> /dev/null | python3 -c 'import json, sys
sys.exit(not any(d["daemon"] == "tcc-solver" and d["answered"] for d in json.load(sys.stdin)))' && break
        sleep 0.1
    done
    target/release/skeleton-adapter --calibration calibration run --input "$tmp/rec$b.json" \
        --scenario tree_pour > "$tmp/skeleton$b.log" 2>&1 &
    pids="$solver $!"
    python3 - "$b" >> "$tmp/live.md" <<'PY'
import json, subprocess, sys, time
b = int(sys.argv[1]); start = time.time(); t0 = onset = decided = None; names = None
while time.time() - start < 12 and decided is None:
    out = subprocess.run(["target/release/assistctl", "status", "--json"], capture_output=True, text=True).stdout
    try:
        solver = [x for x in json.loads(out) if x["daemon"] == "tcc-solver"][0]
        belief, postures = solver["belief"], solver["inputs"][1]["received"]
    except (ValueError, IndexError, KeyError, TypeError):
        belief, postures = None, 0
    now = time.time()
    if t0 is None and postures > 0:
        t0 = now  # the replay's first posture arrived (within one poll)
    t = None if t0 is None else now - t0
    if belief:
        names = belief["branches"]
    if belief and belief["onset"] and onset is None:
        onset = t
    if belief and belief["decided"]:
        decided = (t, belief["decided"])
    time.sleep(0.05)
name = names[b] if names else f"branch {b}"  # the synthesized branch b, in the status's order
fmt = lambda v: "never" if v is None else f"{v:.2f}"
print(f"| {name} | {fmt(onset)} | {fmt(decided and decided[0])} | {decided[1] if decided else '–'} | "
      f"{fmt(decided and decided[0] - 3.0)} |")
if not decided or decided[1] != name:
    sys.exit(f"FAIL: {name}: decided {decided}")
PY
    stop_pids
done
cp "$tmp/live.md" "$out"
cat "$out"
