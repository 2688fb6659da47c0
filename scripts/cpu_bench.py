#!/usr/bin/env python3
"""CPU per daemon, read from outside (/proc/<pid>/stat: user + system time of all threads).

  cpu_bench.py idle --bin DIR --calibration DIR --out FILE [--seconds S]
      Starts each daemon alone in its own iceoryx2 domain with nothing to do (the solver and the
      robot adapter without inputs, the skeleton adapter on a silent UDP port, the marker detector
      on an absent camera device), waits 2 s, then measures S seconds.
  cpu_bench.py busy --assistctl BIN --seconds S --out FILE
      Measures the daemons of the running set (pids from `assistctl status --json`) over S seconds.
  cpu_bench.py table --idle FILE --busy FILE... --out-json FILE --out-md FILE
      Joins them into docs/bench/live/cpu.json and cpu.md (busy: per daemon the runs' values).
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import time

TICK = os.sysconf("SC_CLK_TCK")
TARGET_IDLE_PCT = 1.0


def cpu_s(pid):
    """User + system CPU time of process `pid` (all threads), s."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


def measure(pids, seconds):
    """Per name: % of one core over `seconds`."""
    before = {n: cpu_s(p) for n, p in pids.items()}
    t0 = time.monotonic()
    time.sleep(seconds)
    wall = time.monotonic() - t0
    return {n: 100.0 * (cpu_s(p) - before[n]) / wall for n, p in pids.items()}


def idle(args):
    cal = args.calibration
    scenario = "linear_pour_live"
    commands = {
        "marker-detector": ["--calibration", cal, "run", "--device", "/dev/assist-no-such-camera"],
        "skeleton-adapter": ["--calibration", cal, "run", "--udp", "127.0.0.1:47913", "--scenario", scenario],
        "tcc-solver": ["--calibration", cal, "run", "--scenario", scenario],
        "robot-adapter": ["--calibration", cal, "--scenario", scenario, "run"],
    }
    out = {}
    for name, argv in commands.items():
        prefix = f"cpubench{os.getpid()}_{name.replace('-', '')}_"
        env = dict(os.environ, ASSIST_IOX2_PREFIX=prefix)
        p = subprocess.Popen([os.path.join(args.bin, name)] + argv, env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        try:
            time.sleep(2.0)
            if p.poll() is not None:
                sys.exit(f"cpu_bench: {name} exited at start: {p.stderr.read()}")
            out[name] = measure({name: p.pid}, args.seconds)[name]
        finally:
            p.send_signal(signal.SIGTERM)
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
            # What iceoryx2 keeps per domain (its management segment) goes with the domain.
            for f in os.listdir("/dev/shm"):
                if f.startswith(prefix):
                    os.remove(os.path.join("/dev/shm", f))
        print(f"cpu_bench: {name} idle {out[name]:.2f} % of a core", file=sys.stderr)
    json.dump({"seconds": args.seconds, "idle_pct": out}, open(args.out, "w"), indent=2)


def busy(args):
    # Not check_output: status exits non-zero when a daemon is degraded (the JSON comes all the same).
    status = json.loads(subprocess.run([args.assistctl, "status", "--json"], capture_output=True, text=True).stdout)
    pids = {d["daemon"]: d["pid"] for d in status if d.get("pid")}
    if not pids:
        sys.exit("cpu_bench: no daemon of the set is alive")
    out = measure(pids, args.seconds)
    json.dump({"seconds": args.seconds, "busy_pct": out}, open(args.out, "w"), indent=2)


def table(args):
    idle_pct = json.load(open(args.idle))["idle_pct"]
    runs = [json.load(open(b))["busy_pct"] for b in args.busy]
    names = list(idle_pct)
    rows = {n: {"idle_pct": idle_pct[n], "idle_target_met": idle_pct[n] <= TARGET_IDLE_PCT,
                "busy_pct_runs": [r.get(n) for r in runs]} for n in names}
    doc = {"idle_target_pct": TARGET_IDLE_PCT, "idle_seconds": json.load(open(args.idle))["seconds"],
           "busy_seconds": json.load(open(args.busy[0]))["seconds"], "daemons": rows}
    json.dump(doc, open(args.out_json, "w"), indent=2)
    md = ["# CPU per daemon", "",
          "Written by `scripts/cpu_bench.py` (`scripts/bench.sh`), from /proc/<pid>/stat (user + system, all "
          "threads) on this 2-core VM, in % of one core. Idle: each daemon alone in its own domain with "
          f"nothing to do for {doc['idle_seconds']:.0f} s (solver and robot adapter without inputs, skeleton "
          "adapter on a silent UDP port, marker detector on an absent camera); target ≤ 1 %. Busy: the "
          f"daemon set of `assistctl up` during each live run ({doc['busy_seconds']:.0f} s of the recording).", "",
          "| daemon | idle % | idle ≤ 1 % | busy % per run |", "|---|---|---|---|"]
    for n, r in rows.items():
        busy_s = ", ".join("—" if b is None else f"{b:.1f}" for b in r["busy_pct_runs"])
        md.append(f"| {n} | {r['idle_pct']:.2f} | {'met' if r['idle_target_met'] else 'NOT met'} | {busy_s} |")
    open(args.out_md, "w").write("\n".join(md) + "\n")


def main():
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("idle")
    a.add_argument("--bin", required=True)
    a.add_argument("--calibration", required=True)
    a.add_argument("--seconds", type=float, default=10.0)
    a.add_argument("--out", required=True)
    b = sub.add_parser("busy")
    b.add_argument("--assistctl", required=True)
    b.add_argument("--seconds", type=float, default=20.0)
    b.add_argument("--out", required=True)
    t = sub.add_parser("table")
    t.add_argument("--idle", required=True)
    t.add_argument("--busy", nargs="+", required=True)
    t.add_argument("--out-json", required=True)
    t.add_argument("--out-md", required=True)
    args = ap.parse_args()
    {"idle": idle, "busy": busy, "table": table}[args.cmd](args)


if __name__ == "__main__":
    main()
