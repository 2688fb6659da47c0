#!/usr/bin/env python3
"""Splits the ROS 2 bench's round trips (docs/bench/ros2.json) into their two legs with the echo
peer's receipts (scripts/ros2/iiwa_peer.py --echo --report): out = the peer took the
JointTrajectory − the command's start, back = the round trip − out (the peer's reply written,
sent, taken by our driver). Both clocks are this machine's CLOCK_REALTIME (Rust's
SystemTime, Python's time.time()). Adds the legs' fields to ros2.json and a paragraph to ros2.md."""
import bisect
import json
import sys
from pathlib import Path


def quantile(v, p):
    """Linear interpolation between order statistics (type 7), as `assist_stats::quantile_of`."""
    s = sorted(v)
    h = p * (len(s) - 1)
    lo = int(h)
    hi = min(lo + 1, len(s) - 1)
    return s[lo] + (h - lo) * (s[hi] - s[lo])


def main():
    out, peer = Path(sys.argv[1]), Path(sys.argv[2])
    report = json.loads((out / "ros2.json").read_text())
    receipts = sorted(json.loads(peer.read_text())["received_unix_s"])
    starts, trips = report["command_start_unix_s"], report["ros2_round_trip_ms"]
    legs = []
    for i, (t0, trip) in enumerate(zip(starts, trips)):
        end = starts[i + 1] if i + 1 < len(starts) else float("inf")
        j = bisect.bisect_left(receipts, t0)
        if j < len(receipts) and receipts[j] < end:
            o = (receipts[j] - t0) * 1e3
            if 0.0 <= o <= trip:
                legs.append((o, trip - o))
    if len(legs) < 0.9 * len(starts):
        sys.exit(f"bench_legs: only {len(legs)} of {len(starts)} commands matched a peer receipt")
    outs, backs = [l[0] for l in legs], [l[1] for l in legs]
    fields = {
        "legs_matched": len(legs),
        "out_leg_ms_p50": quantile(outs, 0.5),
        "out_leg_ms_p99": quantile(outs, 0.99),
        "back_leg_ms_p50": quantile(backs, 0.5),
        "back_leg_ms_p99": quantile(backs, 0.99),
    }
    report.update(fields)
    (out / "ros2.json").write_text(json.dumps(report, indent=2) + "\n")
    md = (out / "ros2.md").read_text()
    md += (
        "\nThe round trip split with the peer's receipts (`scripts/ros2/bench_legs.py`; {legs_matched} of {n} "
        "commands matched, this machine's clock on both sides; quantiles pooled over the runs): **out** (start → the Python peer took the "
        "JointTrajectory: our build, serialisation and write, RustDDS, loopback, Cyclone DDS and the peer's "
        "wake-up) p50 {out_leg_ms_p50:.3} ms, p99 {out_leg_ms_p99:.3} ms; **back** (the peer took it → our "
        "driver has taken the JointState: the peer's reply and serialisation, Cyclone DDS, loopback, RustDDS, our "
        "take, the bench woken by the JointState's arrival) p50 {back_leg_ms_p50:.3} ms, "
        "p99 {back_leg_ms_p99:.3} ms.\n"
    ).format(n=len(starts), **fields)
    (out / "ros2.md").write_text(md)
    print("legs: out p50 {out_leg_ms_p50:.3} p99 {out_leg_ms_p99:.3} ms, back p50 {back_leg_ms_p50:.3} "
          "p99 {back_leg_ms_p99:.3} ms ({legs_matched} matched)".format(**fields))


if __name__ == "__main__":
    main()
