#!/usr/bin/env python3
"""The solver's work per unknown keyframe, counted, not timed: runs `tcc-solver work` under
valgrind's cachegrind for chains of the linear pour and writes docs/bench/solver_work.{json,md}.

Wall time on this shared 2-core machine is noisy and includes the memory hierarchy; instruction
counts are deterministic and say whether the work itself grows linearly in keyframes. Each figure is
a difference of two runs (the work minus the same program building the problem only), so the
problem's construction cancels. Cache misses are simulated with the last level set to one core's
L2 (2 MiB, 16-way, 64 B lines), the level the factor outgrows on the longer chains.

usage: solver_work.py TCC_SOLVER OUT_DIR [--keyframes 5 20 50 100] [--units 3] [--solve 50]
Standard library only; needs valgrind (scripts/setup.sh installs it)."""
import argparse
import json
import os
import re
import subprocess
import tempfile

L2 = "--LL=2097152,16,64"


def cachegrind(cmd, cache_sim, scratch):
    """(events dict of the whole run, stdout) of `cmd` under cachegrind."""
    out = os.path.join(scratch, "cg.out")
    args = ["valgrind", "--tool=cachegrind", "--cachegrind-out-file=" + out,
            "--cache-sim=" + ("yes" if cache_sim else "no")] + ([L2] if cache_sim else []) + cmd
    run = subprocess.run(args, capture_output=True, text=True)
    if run.returncode != 0:
        raise SystemExit("solver_work: %s failed (exit %d):\n%s" % (" ".join(cmd), run.returncode, run.stderr[-2000:]))
    events = summary = None
    with open(out, encoding="utf-8") as f:
        for line in f:
            if line.startswith("events:"):
                events = line.split()[1:]
            elif line.startswith("summary:"):
                summary = [int(v) for v in line.split()[1:]]
    if not events or not summary:
        raise SystemExit("solver_work: no events/summary line in cachegrind's output for %s" % " ".join(cmd))
    return dict(zip(events, summary)), run.stdout


def field(stdout, name):
    m = re.search(r"\b%s=(\d+)" % name, stdout)
    if not m:
        raise SystemExit("solver_work: `%s=` missing from tcc-solver work's output: %r" % (name, stdout))
    return int(m.group(1))


def measure(solver, calibration, k, units, solve, scratch):
    base = [solver, "--calibration", calibration, "work", "--keyframes", str(k)]
    u0, _ = cachegrind(base + ["--units", "0"], True, scratch)
    u1, out = cachegrind(base + ["--units", str(units)], True, scratch)
    s0, _ = cachegrind(base + ["--solve", "0"], False, scratch)
    s1, sout = cachegrind(base + ["--solve", str(solve)], False, scratch)
    unknown_kf = k - 1
    iterations = field(sout, "iterations")
    per_unit = lambda key: (u1[key] - u0[key]) / units / unknown_kf
    return {
        "keyframes": k,
        "unknown_keyframes": unknown_kf,
        "unknowns": field(out, "unknowns"),
        "units": units,
        "unit_instructions_per_unknown_keyframe": per_unit("Ir"),
        "unit_d1_misses_per_unknown_keyframe": per_unit("D1mr") + per_unit("D1mw"),
        "unit_l2_misses_per_unknown_keyframe": per_unit("DLmr") + per_unit("DLmw"),
        "solve_iterations": iterations,
        "solve_instructions_per_unknown_keyframe_per_iteration": (s1["Ir"] - s0["Ir"]) / max(iterations, 1) / unknown_kf,
    }


def markdown(rows, solve):
    first = rows[0]
    lines = [
        "# Solver work per unknown keyframe (counted)\n",
        "Written by `scripts/solver_work.py` (`scripts/bench.sh`): `tcc-solver work` under valgrind's cachegrind on the linear pour repeated as a "
        "chain (its first sampled base pose, seed 7). A unit iteration is one of each part (kinematics, rows + Jacobian, cost + gradient, H "
        "assembly, numeric factorisation, one solve) at the initial guess; a solve iteration is the mean over the first %d iterations of the solve "
        "(or until it converges). Each figure is the run with the work minus the run that only builds the problem. Misses are simulated, the last "
        "level set to one core's L2 (2 MiB).\n" % solve,
        "| keyframes | unknowns | unit iteration: instructions per unknown keyframe | vs %d keyframes | D1 misses per unknown keyframe | L2 (2 MiB) misses per unknown keyframe | vs %d keyframes | solve iterations counted | solve iteration: instructions per unknown keyframe | vs %d keyframes |" % (
            first["keyframes"], first["keyframes"], first["keyframes"]),
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append("| %d | %d | %.0f | %.2f | %.0f | %.0f | %.2f | %d | %.0f | %.2f |" % (
            r["keyframes"], r["unknowns"], r["unit_instructions_per_unknown_keyframe"],
            r["unit_instructions_per_unknown_keyframe"] / first["unit_instructions_per_unknown_keyframe"],
            r["unit_d1_misses_per_unknown_keyframe"], r["unit_l2_misses_per_unknown_keyframe"],
            r["unit_l2_misses_per_unknown_keyframe"] / max(first["unit_l2_misses_per_unknown_keyframe"], 1e-9),
            r["solve_iterations"], r["solve_instructions_per_unknown_keyframe_per_iteration"],
            r["solve_instructions_per_unknown_keyframe_per_iteration"] / first["solve_instructions_per_unknown_keyframe_per_iteration"]))
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("solver", help="the tcc-solver binary")
    ap.add_argument("out", help="output folder (solver_work.json, solver_work.md)")
    ap.add_argument("--calibration", default="calibration")
    ap.add_argument("--keyframes", type=int, nargs="+", default=[5, 20, 50, 100])
    ap.add_argument("--units", type=int, default=3, help="unit iterations counted per chain")
    ap.add_argument("--solve", type=int, default=50, help="solve iterations counted per chain (at most)")
    a = ap.parse_args()
    if a.units < 1 or a.solve < 1 or min(a.keyframes) < 2:
        raise SystemExit("solver_work: --units and --solve must be ≥ 1 and every --keyframes ≥ 2")
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for k in a.keyframes:
            rows.append(measure(a.solver, a.calibration, k, a.units, a.solve, scratch))
            print("solver_work: %d keyframes: %.0f instructions per unknown keyframe per unit iteration, %.0f per solve iteration" % (
                k, rows[-1]["unit_instructions_per_unknown_keyframe"], rows[-1]["solve_instructions_per_unknown_keyframe_per_iteration"]))
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "solver_work.json"), "w", encoding="utf-8") as f:
        json.dump(rows, f, indent=2)
        f.write("\n")
    md = markdown(rows, a.solve)
    with open(os.path.join(a.out, "solver_work.md"), "w", encoding="utf-8") as f:
        f.write(md)
    print(md)


if __name__ == "__main__":
    main()
