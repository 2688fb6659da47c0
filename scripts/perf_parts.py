"""docs/PERFORMANCE.md's section 3, the system's parts against their peers: kinematics (against
Pinocchio), AprilTag detection (against pupil-apriltags), IPC (against a Unix socket), retargeting,
robot planning and the ROS 2 edge, each from its bench JSON in docs/bench/."""
import os
import re

from perf_common import GAPS, SPREAD_NONE, load, md_find, missing, n, ni, ok, r, spread, table, written


def section_kinematics(bench, pin):
    d, src = load(bench, "model.json")
    out = ["## Kinematics against Pinocchio\n"]
    if d is None:
        return missing("Kinematics", src, out)
    names = {"fk": "FK (all joints)", "fk_two_hand_jacobians": "FK + both hand Jacobians", "fk_gravity": "FK + gravity torques"}
    cpp = d.get("pinocchio_cpp")
    py = lambda x: (n(x["pinocchio_python_us"]), r(x["ours_us_median"] / x["pinocchio_python_us"]))  # noqa: E731
    cc = lambda x: ("%s [%s–%s]" % (n(x["pinocchio_cpp_us"]["median"]), n(x["pinocchio_cpp_us"]["min"]), n(x["pinocchio_cpp_us"]["max"])),  # noqa: E731
                    r(x.get("ours_over_pinocchio_cpp") or x["ours_us_median"] / x["pinocchio_cpp_us"]["median"])) if x.get("pinocchio_cpp_us") else ("–", "–")
    rows = [(names.get(x["operation"], x["operation"]), "%s [%s–%s]" % (n(x["ours_us_median"]), n(x["ours_us_min"]), n(x["ours_us_max"])))
            + cc(x) + py(x) for x in d["results"]]
    out.append("%s DoF human model (`%s`), %d calls × %d repeats, one thread; median [min–max] µs per call over the repeats. Pinocchio %s in the same run: "
               "its C++ API (`scripts/pinocchio/bench_pin.cpp`, the same calls and repeats)%s, and its Python API, best of 5 runs "
               "(`scripts/pinocchio/bench_pin.py`, no spread recorded; ~1 µs of Python per returned Jacobian).\n" % (
                   d["dof"], d["model"], d["calls"], d["repeats"], d["pinocchio"]["version"], "" if cpp else " (not run: model.json has no `pinocchio_cpp`)"))
    out.append(table(["operation", "ours µs", "Pinocchio C++ µs", "ours / Pinocchio C++ (medians)", "Pinocchio Python µs (best of 5)", "ours / Pinocchio Python"], rows))
    out.append(src + "\n")
    jac = next((x for x in d["results"] if x["operation"] == "fk_two_hand_jacobians"), None)
    if jac and cpp and cpp.get("fk_two_hand_jacobians_per_frame_api"):
        alt = cpp["fk_two_hand_jacobians_per_frame_api"]
        out.append("Pinocchio's C++ FK + hand Jacobians is timed with `computeJointJacobians` (every joint's Jacobian, then the two frames'); its per-frame "
                   "`computeFrameJacobian` twice after FK takes %s [%s–%s] µs, ours %s of that%s. Ours and the C++ bench alternate over %d rounds (two processes); "
                   "each ratio is the median of the rounds' ratios.\n" % (n(alt["median"]), n(alt["min"]), n(alt["max"]),
                                                                       r(cpp.get("ours_over_per_frame_api") or jac["ours_us_median"] / alt["median"]),
                                                                       "; with Pinocchio's usual free-flyer base instead of the composite of six 1-DoF joints (our coordinates) "
                                                                       "%s µs, ours %s of that" % (n(cpp["fk_two_hand_jacobians_free_flyer"]["median"]), r(cpp["ours_over_free_flyer"]))
                                                                       if cpp.get("fk_two_hand_jacobians_free_flyer") else "", d.get("rounds", 1)))
    elif jac and d.get("cpp_reference_us"):
        out.append("Pinocchio's C++ loop was not timed in this run: the reference figure %s µs (FK + two hand Jacobians, 39-DoF humanoid, this machine, "
                   "`../shared/reference/solver-peers.md`, via model.json `cpp_reference_us`) gives ours %s of it; **not a same-run ratio, and a different "
                   "model** (ours %d DoF).\n" % (n(d["cpp_reference_us"]), r(jac["ours_us_median"] / d["cpp_reference_us"]), d["dof"]))
        GAPS.append(("Kinematics", "no same-run timing against Pinocchio C++; the Python figure includes ~1 µs per returned Jacobian and is a best-of-5 (ours a median)"))
    if cpp:
        GAPS.append(("Kinematics", "ours and Pinocchio C++ alternate as two processes over %d rounds, not within one process" % d.get("rounds", 1)))
    c, _ = load(bench, "casadi.json")
    if pin:
        out.append("Correctness (`scripts/pinocchio/check_models.py`, run by `scripts/test.sh`; quoted from docs/GUIDE.md Results, no JSON): frame poses, frame Jacobians "
                   "and gravity torques at %s random configurations each agree to ≤ %s (tolerance %s).\n" % (pin[1], pin[2], pin[3]))
    if c:
        fk = max(max(s["check_fk_vs_pinocchio_max_abs"].values()) for s in c["samples"])
        out.append("On the CasADi export (docs/bench/casadi.json) our FK agrees with Pinocchio to %s (max abs over %d samples).\n" % (n(fk), len(c["samples"])))
    out.append("**Where we stand.** The paper reports no kinematics timing (Rcs). For FK + both hand Jacobians we take %s Pinocchio's C++ time and %s "
               "its Python API's (same run).\n" % (r(jac.get("ours_over_pinocchio_cpp") or jac["ours_us_median"] / jac["pinocchio_cpp_us"]["median"]) if jac and jac.get("pinocchio_cpp_us") else "–",
                                                  r(jac["ours_us_median"] / jac["pinocchio_python_us"]) if jac else "–"))
    return out, jac and (jac["ours_us_median"], jac["pinocchio_python_us"], (jac.get("pinocchio_cpp_us") or {}).get("median"), jac.get("ours_over_pinocchio_cpp"))


def section_perception(bench, pupil):
    d, src = load(bench, "perception.json")
    out = ["## AprilTag detection (against pupil-apriltags)\n"]
    if pupil:
        out.append("Correctness (`shared/perception/tests/detect.rs`, in CI; quoted from docs/GUIDE.md Results, no JSON): %s tags on the pupil reference images "
                   "in %s image × setting cases, the same tags as pupil-apriltags and every corner within %s px.\n" % (pupil[1], pupil[2], pupil[3]))
    if d is None:
        return missing("Perception", src, out)
    p = lambda k: "%s (%s–%s)" % (n(d[k]["median"]), n(d[k]["p10"]), n(d[k]["p90"]))
    out.append("Rendered recording of the pour scene: %d frames, %d×%d px, %s tags per frame; median (p10–p90) over the frames of 3 passes.\n" % (
        d["frames"], d["width"], d["height"], n(d["tags_per_frame"])))
    out.append(table(["detection, 1 thread ms", "detection, 2 threads ms", "2 threads / 1 thread speed-up (same run)", "pipeline (detect + PnP + filter) ms",
                      "daemon frame → ObjectPoses p50 / p99 ms"],
                     [(p("detect_ms_1_thread"), p("detect_ms_2_threads"), r(d["two_thread_speedup"]), p("pipeline_ms_1_thread"),
                       "%s / %s (%d frames)" % (n(d["daemon_latency_ms_p50"]), n(d["daemon_latency_ms_p99"]), d["daemon_frames"]))]))
    out.append(src + "\n")
    modes = [("tracking_sweep", "one tile of a grid per frame, a lost tag's tile first (the daemon's default)"),
             ("tracking", "a full-frame search every 15 frames or when a tag is lost, in the frame"),
             ("tracking_background", "the same full-frame searches on their own thread, frames paced at 30 Hz")]
    rows = []
    for key, how in modes:
        t = d.get(key)
        if t:
            worst = t.get("detect_ms_max_after_first")
            rows.append((how, "%s (%s–%s)" % (n(t["detect_ms"]["median"]), n(t["detect_ms"]["p10"]), n(t["detect_ms"]["p90"])),
                         n(worst) if worst is not None else "–", r(t["speedup_over_full_frame"]), "%d / %d" % (t["full_frame_searches"], t["frames"]),
                         "%d / %d" % (t["same_tags_frames"], t["frames"]), "met" if t["detect_ms"]["median"] <= 8.0 else "not met"))
    if rows:
        out.append("Tracking detection (regions around the last tags, the first frame searched whole; new and lost tags found as the mode says), "
                   "1 thread, on the same frames in the same run: ms per frame median (p10–p90); the slowest frame after the first; full-frame "
                   "detection's median over tracking's; issue 20's target is 8 ms per frame.\n")
        out.append(table(["mode", "ms per frame", "slowest after the first ms", "speed-up over full frame", "full-frame searches / frames",
                          "same tags as a full search / frames", "≤ 8 ms median"], rows))
    md = os.path.join(bench, "perception.md")
    lib = re.search(r"libapriltag alone was measured at ([\d.]+)–([\d.]+) ms", open(md, encoding="utf-8").read()) if os.path.isfile(md) else None
    if lib:
        out.append("libapriltag alone on real 1280×720 images: %s–%s ms (from `docs/bench/perception.md`, after `../shared/reference/perception-opencv-apriltag.md`): "
                   "a different run on different images, so no ratio is given; our 1-thread detection of rendered frames (%s ms) is slower than that%s.\n" % (
                       lib[1], lib[2], n(d["detect_ms_1_thread"]["median"]),
                       ", and so is pupil-apriltags on the same rendered frames (below): the frames, not the binding, cost the time" if d.get("pupil") else ""))
    peer = d.get("pupil")
    if peer:
        out.append("pupil-apriltags %s (its own libapriltag build) on the same frames with the same settings, in the same `scripts/bench.sh` run "
                   "(`scripts/pupil/bench_pupil.py`, 3 passes): median (p10–p90) ms per frame.\n" % peer["version"])
        out.append(table(["detector", "1 thread ms", "2 threads ms", "tags per frame"],
                         [("ours (Debian's libapriltag through our bindings)", p("detect_ms_1_thread"), p("detect_ms_2_threads"), n(d["tags_per_frame"])),
                          ("pupil-apriltags", "%s (%s–%s)" % (n(peer["detect_ms_1_thread"]["median"]), n(peer["detect_ms_1_thread"]["p10"]), n(peer["detect_ms_1_thread"]["p90"])),
                           "%s (%s–%s)" % (n(peer["detect_ms_2_threads"]["median"]), n(peer["detect_ms_2_threads"]["p10"]), n(peer["detect_ms_2_threads"]["p90"])),
                           n(peer["tags_per_frame"]))]))
        out.append("Ours takes %s pupil-apriltags' time with 1 thread and %s with 2 (ratio of medians, same run).\n" % (
            r(peer["ours_over_pupil_1_thread"]), r(peer["ours_over_pupil_2_threads"])))
        if abs(peer["tags_per_frame"] - d["tags_per_frame"]) > 1e-9:
            GAPS.append(("Perception", "pupil-apriltags finds %s tags per frame on the bench frames, ours %s" % (n(peer["tags_per_frame"]), n(d["tags_per_frame"]))))
    else:
        GAPS.append(("Perception", "detection time is not compared with pupil-apriltags in the same run (perception.json has no `pupil`): pupil is compared for correctness only"))
    slower = lib and d["detect_ms_1_thread"]["median"] > float(lib[2]) and not peer
    GAPS.append(("Perception", ("detection on the rendered frames is slower than libapriltag on real images (other run); " if slower else "") +
                 "one bench run, spread within it only"))
    out.append("**Where we stand.** The paper detects fiducial markers but reports no detection time or rate.\n")
    return out, d


def section_ipc(bench):
    d, src = load(bench, "ipc.json")
    out = ["## IPC latency\n"]
    if d is None:
        return missing("IPC", src, out)
    for x in d:
        x.setdefault("configuration", "default")
    configs = list(dict.fromkeys(x["configuration"] for x in d))
    runs = min(x.get("runs", 1) for x in d)
    out.append("One-way latency, publisher to a WaitSet subscriber in another process; %s.\n" % (
        "per type the p50 and p99 of each of %d runs (interleaved over the types): median (min–max) over the runs; max and received over all runs" % runs
        if runs > 1 else "per type p50, p99 and max over the messages of one run"))
    if len(configs) > 1:
        out.append("Under two system configurations, each type under both in every run: `default` (the default scheduler; an idle core halts, and on this "
                   "VM waking a halted vCPU costs tens of µs) and `realtime` (publisher and subscriber under SCHED_FIFO 50 and a PM QoS request of 0 µs "
                   "held on /dev/cpu_dma_latency, so idle cores poll: what a robot PC runs its daemons under).\n")
    peer = all("unix_socket" in x for x in d)
    head = ["configuration", "message", "payload bytes", "iceoryx2 p50 µs", "iceoryx2 p99 µs", "iceoryx2 max µs", "received"]
    rows = [(x["configuration"], x["message"], x["payload_bytes"], spread(x, "p50_us", none=""), spread(x, "p99_us", none=""), n(x["max_us"]), x["received"]) for x in d]
    if peer:
        head += ["Unix socket p50 µs", "Unix socket p99 µs", "socket p50 / iceoryx2 p50 (same run)"]
        rows = [row + (spread(x["unix_socket"], "p50_us", none=""), spread(x["unix_socket"], "p99_us", none=""), r(x["unix_socket_over_iceoryx2_p50"]))
                for row, x in zip(rows, d)]
        out.append("Peer, in the same runs: the same payload bytes over a Unix stream socket, the subscriber blocked in `read` (copied into and out of the kernel).\n")
    out.append(table(head, rows))
    out.append(src + "\n")
    summary = None
    for config in configs:
        c = [x for x in d if x["configuration"] == config]
        worst = max(x["p99_us"] for x in c)
        over = ", ".join("%s %s" % (x["message"], n(x["p99_us"])) for x in c if x["p99_us"] > 60)
        if peer:
            ratios = [x["unix_socket_over_iceoryx2_p50"] for x in c]
            big = max(c, key=lambda x: x["payload_bytes"])
            socket_missed = ", ".join(x["message"] for x in c if not x.get("socket_target_met", True))
            out.append("**Where we stand (%s).** The paper reports no IPC figures. Against a Unix socket in the same run the p50 ratio socket / iceoryx2 is %s–%s "
                       "(largest payload, %s of %d B: %s; issue 20's socket target missed by: %s); the worst iceoryx2 p99 (%s µs%s) against issue 20's target of 60 µs: %s%s.\n" % (
                           config, r(min(ratios)), r(max(ratios)), big["message"], big["payload_bytes"], r(big["unix_socket_over_iceoryx2_p50"]),
                           socket_missed or "none", n(worst), ", median over %d runs" % runs if runs > 1 else "", "met" if worst <= 60 else "not met",
                           " (over 60 µs: %s)" % over if over else ""))
        else:
            out.append("**Where we stand (%s).** The paper reports no IPC figures and no peer transport was timed in this run; the worst p99 (%s µs%s) against issue 20's target of 60 µs: %s.\n" % (
                config, n(worst), ", median over %d runs" % runs if runs > 1 else "", "met" if worst <= 60 else "not met"))
        sock = (min(x["unix_socket"]["p50_us"] for x in c), max(x["unix_socket"]["p50_us"] for x in c),
                min(x["unix_socket_over_iceoryx2_p50"] for x in c), max(x["unix_socket_over_iceoryx2_p50"] for x in c)) if peer else None
        summary = (min(x["p50_us"] for x in c), max(x["p50_us"] for x in c), min(x["p99_us"] for x in c), worst, runs, sock, config)
    if peer and runs > 1:
        GAPS.append(("IPC", "the spread is over %d runs of one bench invocation" % runs))
    elif not peer:
        GAPS.append(("IPC", "no peer transport measured in the same run" + ("; the spread is over %d runs of one bench invocation" % runs if runs > 1 else "; one run, no spread across runs")))
    # The headline: the last configuration (realtime where measured).
    return out, summary


def section_skeleton(bench):
    d, src = load(bench, "skeleton.json")
    out = ["## Retargeting\n"]
    if d is None:
        return missing("Retargeting", src, out)
    t = md_find(bench, "skeleton.md", r"Target ≤ ([\d.]+) ms per frame \((\d+) Hz leaves (\d+) ms\)")
    tgt, per = (float(t[1]), float(t[3])) if t else (None, None)
    passes = [x for x in d.get("ms_per_frame_median_per_repeat") or [] if ok(x)]
    out.append(table(["frames fitted / read", "ms per frame median / p95 (first pass)", "median ms per frame of each pass: median (min–max)",
                      "joint residual median / p95 mm", "fitted stature m", "p95 / %s ms target (skeleton.md)" % ni(tgt), "median / %s ms frame period" % ni(per)],
                     [("%d / %d" % (d["frames_fitted"], d["frames_read"]), "%s / %s" % (n(d["ms_per_frame"]), n(d["ms_per_frame_p95"])),
                       "%s over %d passes" % (spread(d, "ms_per_frame_median_per_repeat"), len(passes)) if passes else "one pass (not repeated)",
                       "%s / %s" % (n(d["median_residual_mm"]), n(d["p95_residual_mm"])), n(d["fitted_stature_m"]), r(d["ms_per_frame_p95"] / tgt) if tgt else "–", "%.2f %%" % (100 * d["ms_per_frame"] / per) if per else "–")]))
    out.append(src + " Spread: p95 over the frames of the first pass%s.\n" % (
        "; median (min–max) of the per-pass medians over %d passes over the same recording" % len(passes) if passes else ""))
    out.append("**Where we stand.** The paper tracks the person with the Azure Kinect at 5 Hz and gives no retargeting time; no peer retargeting was timed.\n")
    GAPS.append(("Retargeting", "no peer; " + ("%d passes over one %d-frame recording (spread across passes, not across recordings)" % (len(passes), d["frames_read"])
                                               if len(passes) > 1 else "one pass over %d frames, no repeated runs" % d["frames_read"])))
    return out, d


def section_robot(bench):
    d, src = load(bench, "robot.json")
    out = ["## Robot planning\n"]
    if d is None:
        return missing("Robot", src, out)
    reps = len(d.get("plan_ms_median_per_repeat") or [])
    each = lambda k: ("%s; per repeat %s" % (n(d[k]), spread(d, k + "_per_repeat")) if d.get(k + "_per_repeat") else n(d[k]) + " (median only)")
    out.append(table(["goals planned", "plan ms median / p95 / max (all goals)", "plan ms, median of each repeat: median (min–max)", "push ms: all goals; per repeat",
                      "pick-and-place ms: all goals; per repeat", "IK µs", "median plan / IK (same run)", "p95 / 20 ms target"],
                     [("%d / %d" % (d["planned"], d["goals"]), "%s / %s / %s" % (n(d["plan_ms_median"]), n(d["plan_ms_p95"]), n(d["plan_ms_max"])),
                       "%s over %d repeats" % (spread(d, "plan_ms_median_per_repeat"), reps) if reps else SPREAD_NONE,
                       each("push_ms_median"), each("pick_and_place_ms_median"), n(d["ik_us_median"]) + " (median only)",
                       r(d["plan_in_ik_solves"]), r(d["plan_ms_p95"] / d["target_ms"]))]))
    out.append(src + (" Per repeat: the median of each repeat, median (min–max) over the repeats; each repeat samples its own seed of goals, so the "
                      "range mixes goal sets with machine noise.\n" if reps else "\n"))
    if d["plan_ms_max"] > d["target_ms"]:
        GAPS.append(("Robot", "worst plan %s ms exceeds the %s ms target (p95 %s ms %s)" % (n(d["plan_ms_max"]), n(d["target_ms"]), n(d["plan_ms_p95"]),
                                                                                         "within" if d["plan_ms_p95"] <= d["target_ms"] else "beyond it too")))
    out.append("**Where we stand.** The paper omits continuous trajectories and reports no planning time; no peer planner was timed.\n")
    return out, d


def over_target(d):
    """A ROS 2 bench report's added p99 (the median of its runs) and whether it, or any run, is over the target."""
    added = d.get("added_ms_p99_median_of_runs", d["added_ms_p99"])
    runs = d.get("ros2_round_trip_ms_p99_per_run") or []
    target = d["target_added_ms_p99"]
    return added, added > target or any(x - d["sim_ms_p99"] > target for x in runs)


def section_ros2(bench):
    d, src = load(bench, "ros2.json")
    out = ["## The ROS 2 edge\n"]
    if d is None:
        return missing("ROS 2", src, out)
    runs = d.get("ros2_round_trip_ms_p99_per_run") or []
    out.append(table(["commands × runs", "round trip ms p50 / p99 / max (all)", "p99 of each run, ms", "simulated p99 ms", "added at p99: median of runs / target"],
                     [("%d × %d" % (d["commands"], d.get("runs", 1)), "%s / %s / %s" % (n(d["ros2_round_trip_ms_p50"]), n(d["ros2_round_trip_ms_p99"]), n(d["ros2_round_trip_ms_max"])),
                       ", ".join(n(x) for x in runs) or SPREAD_NONE, n(d["sim_ms_p99"]),
                       "%s / ≤ %s ms" % (n(over_target(d)[0]), n(d["target_added_ms_p99"])))]))
    out.append(src + " A command's start until the driver reports the commanded position, through RustDDS and a Cyclone DDS peer (Python) that "
               "echoes the trajectory's end in a JointState at once; loopback in its own network namespace; the simulated driver beside it.\n")
    if "out_leg_ms_p99" in d:
        out.append("Split with the peer's receipts (this machine's clock on both sides, %d commands matched, pooled over the runs): out (start → the Python peer took the "
                   "trajectory) p50 %s ms, p99 %s ms; back (→ our driver took the JointState) p50 %s ms, p99 %s ms; `Driver::start` alone "
                   "(feedback taken, matching checked, two trajectories written) p50 %s ms, p99 %s ms.\n" % (d["legs_matched"], n(d["out_leg_ms_p50"]), n(d["out_leg_ms_p99"]),
                   n(d["back_leg_ms_p50"]), n(d["back_leg_ms_p99"]), n(d["ros2_start_ms_p50"]), n(d["ros2_start_ms_p99"])))
    added, over = over_target(d)
    rt, rt_src = load(bench, "ros2_realtime/ros2.json")
    if rt is not None:
        rt_added, rt_over = over_target(rt)
        out.append(rt_src + " The same bench in the robot PC's configuration (the adapter at SCHED_FIFO 70, the controller peer at 50, the CPU "
                   "latency request of 0 µs held): added at p99 %s ms (median of %d runs) against the ≤ %s ms target; legs p99 out %s ms, back %s ms; "
                   "`Driver::start` p99 %s ms.\n" % (n(rt_added), rt.get("runs", 1), n(rt["target_added_ms_p99"]), n(rt["out_leg_ms_p99"]),
                                                      n(rt["back_leg_ms_p99"]), n(rt["ros2_start_ms_p99"])))
        if rt_over:
            GAPS.append(("ROS 2", "in the robot PC's configuration the edge adds %s ms at p99 against the ≤ %s ms target" % (n(rt_added), n(rt["target_added_ms_p99"]))))
        if over:
            GAPS.append(("ROS 2", "with every process SCHED_OTHER the edge adds %s ms at p99 (median of %d runs; per run %s ms; in the robot PC's "
                                   "configuration %s ms)" % (n(added), len(runs), ", ".join(n(x) for x in runs), n(rt_added))))
    elif over:
        legs = (" (out leg p99 %s ms, back leg p99 %s ms)" % (n(d["out_leg_ms_p99"]), n(d["back_leg_ms_p99"]))) if "out_leg_ms_p99" in d else ", and no one-way time was taken"
        GAPS.append(("ROS 2", "the edge adds %s ms at p99 (median of %d runs; per run %s ms) against the ≤ %s ms target; the round trip includes the Python "
                               "peer's reaction%s" % (n(added), len(runs), ", ".join(n(x) for x in runs), n(d["target_added_ms_p99"]), legs)))
    return out, d
