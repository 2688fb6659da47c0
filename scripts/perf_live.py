"""docs/PERFORMANCE.md's end-to-end section: the live runs of the daemon set (docs/bench/live/runs/run*.json,
docs/bench/live/report.json) against issue 20's targets, and the CPU per daemon (docs/bench/live/cpu.json)."""
import glob
import json
import os
import re

from perf_common import GAPS, rel, load, written, ok, n, spread, table


def section_cpu(bench):
    d, src = load(os.path.join(bench, "live"), "cpu.json")
    if d is None:
        GAPS.append(("End to end", "CPU per daemon: " + src))
        return []
    rows = [(name, n(x["idle_pct"]), "met" if x["idle_target_met"] else "not met", ", ".join(n(b) if b is not None else "–" for b in x["busy_pct_runs"]))
            for name, x in d["daemons"].items()]
    for name, x in d["daemons"].items():
        if not x["idle_target_met"]:
            GAPS.append(("End to end", "%s uses %s %% of a core idle (target ≤ %s %%)" % (name, n(x["idle_pct"]), n(d["idle_target_pct"]))))
    return [table(["daemon", "idle % of a core", "idle ≤ 1 %", "busy % per live run"], rows),
            "Source: `%s` (`scripts/cpu_bench.py`, from /proc: idle each daemon alone with nothing to do for %s s, busy %s s of each live run).\n" % (
                rel(os.path.join(bench, "live", "cpu.json")), n(d["idle_seconds"]), n(d["busy_seconds"]))]


def targets(runs):
    """Issue 20's live targets over the runs: frame -> goal p50 <= 20 ms and p99 <= 40 ms, first valid goal -> command <= 0.1 s."""
    def worst(key):
        v = [x.get(key) for x in runs if ok(x.get(key))]
        return max(v) if v else None
    p50, p99, cmd = worst("frame_to_goal_ms_p50"), worst("frame_to_goal_ms_p99"), worst("first_goal_to_command_s")
    verdict = lambda v, t: "not measured" if v is None else ("met" if v <= t else "not met")
    return ("Issue 20's targets, worst run: frame → goal p50 %s ms (≤ 20: %s), p99 %s ms (≤ 40: %s); first valid goal → robot command %s s (≤ 0.1: %s).\n" % (
        n(p50), verdict(p50, 20.0), n(p99), verdict(p99, 40.0), n(cmd), verdict(cmd, 0.1)))


def section_live(bench):
    path = os.path.join(bench, "live", "report.json")
    d, src = load(os.path.join(bench, "live"), "report.json")
    paths = sorted(glob.glob(os.path.join(bench, "live", "runs", "run*.json")), key=lambda p: int(re.sub(r"\D", "", os.path.basename(p)) or 0))
    runs = []
    for p in paths:
        with open(p, encoding="utf-8") as f:
            runs.append(json.load(f))
    out = ["## End to end: camera frame → the intervention goal that first uses it\n"]
    if d is None and not runs:
        GAPS.append(("End to end", src))
        out.append(table(["p50 ms", "p99 ms"], [("not measured (%s absent)" % rel(path), "–")]))
        return out + ["\n"], None
    if runs:
        keys = ("duration_s", "frame_to_goal_ms_p50", "frame_to_goal_ms_p99", "camera_hz", "posture_hz", "goals_hz")
        agg = {k: [x.get(k) for x in runs] for k in keys}
        out.append(table(["scenario", "runs", "duration s", "frame → goal p50 ms", "frame → goal p99 ms", "camera Hz", "HumanPosture Hz", "goals Hz", "events per run"],
                         [(runs[0].get("scenario", "?"), len(runs)) + tuple(spread(agg, k) for k in keys) + (" / ".join(str(len(x.get("events", []))) for x in runs),)]))
        out.append("Source: `%s`%s (%d run%s, written %s). p50/p99 over the camera frames of each recorded run of the daemon set (`assistctl record`, "
                   "`tcc-solver live-report`); median (min–max) over the runs%s.\n" % (
                       rel(paths[0]), " … `%s`" % os.path.basename(paths[-1]) if len(paths) > 1 else "", len(runs), "s" if len(runs) > 1 else "",
                       written(*paths),
                       "; `%s` is the first run's full report" % rel(path) if d is not None else ""))
        head = "p50 %s / p99 %s ms (%d run%s)" % (spread(agg, "frame_to_goal_ms_p50"), spread(agg, "frame_to_goal_ms_p99"), len(runs), "s" if len(runs) > 1 else "")
        if len(runs) < 2:
            GAPS.append(("End to end", "one live run: p50/p99 over its frames, no spread across runs"))
        elif len({json.dumps(x, sort_keys=True) for x in runs}) == 1:
            GAPS.append(("End to end", "the %d run files in %s are identical: no independent spread across runs" % (len(runs), rel(os.path.dirname(paths[0])))))
    else:
        out.append(table(["scenario", "duration s", "frame → goal p50 ms", "frame → goal p99 ms", "camera Hz", "HumanPosture Hz", "goals Hz", "events"],
                         [(d.get("scenario", "?"), n(d.get("duration_s")), n(d["frame_to_goal_ms_p50"]), n(d["frame_to_goal_ms_p99"]), n(d["camera_hz"]),
                           n(d["posture_hz"]), n(d["goals_hz"]), len(d.get("events", [])))]))
        out.append(src + " p50/p99 over the camera frames of one recorded run of the daemon set (`assistctl record`, `tcc-solver live-report`).\n")
        head = "p50 %s / p99 %s ms (one run)" % (n(d["frame_to_goal_ms_p50"]), n(d["frame_to_goal_ms_p99"]))
        GAPS.append(("End to end", "one live run: p50/p99 over its frames, no spread across runs"))
    split = [x for x in (runs or [d]) if ok(x.get("frame_to_objects_ms_p50")) and ok(x.get("frame_to_goal_ms_p50"))]
    part = (" Of each run's latency, detection (camera frame → its ObjectPoses logged) is p50 %s ms, p99 %s ms; the rest (solve and IPC) p50 %s ms "
            "(differences of the runs' p50s; per frame in `latency.csv`, `frame_to_objects_ms`)." % (
                ", ".join(n(x["frame_to_objects_ms_p50"]) for x in split), ", ".join(n(x["frame_to_objects_ms_p99"]) for x in split),
                ", ".join(n(x["frame_to_goal_ms_p50"] - x["frame_to_objects_ms_p50"]) for x in split))) if split else ""
    out.append(targets(runs or [d]))
    out += section_cpu(bench)
    out.append("**Where we stand.** The paper reports no end-to-end latency (only 5 Hz posture tracking and 1–2 s to converge).%s\n" % part)
    return out, head
