#!/usr/bin/env python3
"""The linear pour solved by a general NLP solver (CasADi 3.8 + IPOPT), against our TCC solver.

For each base-pose sample, in one invocation: `tcc-solver export` writes the compiled problem and
our solve of it (median of repeated solves in that process); this script rebuilds the problem in
CasADi (`tcc_nlp.py`), checks that it is the same problem (CasADi kinematics against Pinocchio on
random configurations; every row at our initial state and at our solution against the values our
export reports; c₁ and c₂ at our solution against ours), solves

    min  w₁ c₁(x) + w₂ c₂(x)   s.t.  lo ≤ g(x) ≤ hi  (every row with a finite bound),
         robot joints within their limits,

with IPOPT from our initial guess (defaults: tol 1e-8, MUMPS, exact Hessian by CasADi's AD), repeats
it for a median time, and evaluates the result with the same formulas. Writes casadi.json and
casadi.md into --out.

Usage: linear_pour.py --tcc-bin target/release/tcc-solver --calibration calibration
                      --samples 0 1 2 3 4 --repeats 5 --out docs/bench
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parent))
from tcc_nlp import Kin, TccNlp, error_ratio, mat  # noqa: E402

BASE = ["base_px", "base_py", "base_pz", "base_rz", "base_ry", "base_rx"]
PIN_KIND = {"Link": pin.FrameType.BODY, "Joint": pin.FrameType.JOINT, "FixedJoint": pin.FrameType.FIXED_JOINT}


def pin_model(urdf_text_or_path, floating):
    if floating:
        root = pin.JointModelComposite()
        for j in (pin.JointModelPX(), pin.JointModelPY(), pin.JointModelPZ(),
                  pin.JointModelRZ(), pin.JointModelRY(), pin.JointModelRX()):
            root.addJoint(j)
        return pin.buildModelFromXML(urdf_text_or_path, root)
    return pin.buildModelFromUrdf(str(urdf_text_or_path))


def check_model(model, pm, base_R, base_p, samples, rng):
    """Max |CasADi − Pinocchio| over every frame pose and the CoM at random configurations."""
    nq = len(model["joints"])
    q = ca.SX.sym("q", nq)
    kin = Kin(model, [q[i] for i in range(nq)], ca.DM(base_R), ca.DM(base_p))
    outs = []
    for f in range(len(model["frames"])):
        R, p = kin.frame(f)
        outs += [ca.reshape(R, 9, 1), p]
    if nq:
        outs.append(kin.com())
    fun = ca.Function("fk", [q], [ca.vertcat(*outs)])
    pd = pm.createData()
    iq = []
    for name in (j["name"] for j in model["joints"]):
        if name in BASE:
            iq.append(pm.joints[pm.getJointId("root_joint")].idx_q + BASE.index(name))
        else:
            iq.append(pm.joints[pm.getJointId(name)].idx_q)
    worst = 0.0
    for _ in range(samples):
        qv = np.array([rng.uniform(-1, 1) if j["lower"] is None else rng.uniform(j["lower"], j["upper"])
                       for j in model["joints"]])
        qp = np.zeros(pm.nq)
        qp[iq] = qv
        pin.framesForwardKinematics(pm, pd, qp)
        ours = np.array(fun(qv)).ravel()
        i = 0
        for fr in model["frames"]:
            R, p = ours[i:i + 9].reshape(3, 3, order="F"), ours[i + 9:i + 12]
            i += 12
            name = fr["name"]
            if name in BASE:
                if name != BASE[-1]:
                    continue
                name = "root_joint"
            M = pd.oMf[pm.getFrameId(name, PIN_KIND[fr["kind"]])]
            Rp, pp = base_R @ M.rotation, base_R @ M.translation + base_p
            worst = max(worst, np.abs(R - Rp).max(), np.abs(p - pp).max())
        if nq:
            com = pin.centerOfMass(pm, pd, qp)
            # Pinocchio leaves bodies fixed to the universe out of the centre of mass; ours includes them.
            m0, c0 = pm.inertias[0].mass, pm.inertias[0].lever
            if m0 > 0:
                com = (pd.mass[0] * com + m0 * c0) / (pd.mass[0] + m0)
            worst = max(worst, np.abs(ours[i:i + 3] - (base_R @ com + base_p)).max())
    return worst


def export(tcc_bin, calibration, sample, repeats, out):
    cmd = [tcc_bin, "--calibration", calibration, "export", "--scenario", "linear_pour",
           "--sample", str(sample), "--repeats", str(repeats), "--out", out]
    print("+", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)
    return json.loads(Path(out).read_text())


def stats(v):
    v = np.asarray(v, dtype=float)
    return {"median": float(np.median(v)), "min": float(v.min()), "max": float(v.max()), "all": [float(x) for x in v]}


def run_sample(doc, repeats, rng):
    res = {"sample": doc["sample"], "base": doc["base"]}
    t0 = time.perf_counter()
    nlp = TccNlp(doc)
    bounded = [(b, r, y) for b, r, y in nlp.rows if b["lo"][r] is not None or b["hi"][r] is not None]
    # Rows that depend on no unknown (tasks on objects that are constants in that keyframe) are
    # constants: dropped (they hold at the start and cannot change); with them the constraint
    # Jacobian has zero rows, see "ipopt_with_constant_rows".
    keep = [(b, r, y) for b, r, y in bounded if ca.depends_on(y, nlp.x)]
    const = [(b, r, y) for b, r, y in bounded if not ca.depends_on(y, nlp.x)]

    def gsys(rows):
        return (ca.vertcat(*[y for _, _, y in rows]),
                [-np.inf if b["lo"][r] is None else b["lo"][r] for b, r, _ in rows],
                [np.inf if b["hi"][r] is None else b["hi"][r] for b, r, _ in rows])

    g, lbg, ubg = gsys(keep)
    all_y = ca.Function("rows", [nlp.x], [ca.vertcat(*[y for _, _, y in nlp.rows])])
    cost = ca.Function("cost", [nlp.x], [nlp.c, nlp.c1, nlp.c2])
    lbx, ubx = nlp.robot_bounds()
    res["nlp"] = {"variables": nlp.n, "constraints": len(keep), "rows_total": len(nlp.rows),
                  "rows_unbounded_dropped": len(nlp.rows) - len(bounded),
                  "rows_constant_dropped": [f"{b['name']}[{r}]" for b, r, _ in const],
                  "rows_constant_max_error_ratio": error_ratio(const, [float(ca.evalf(y)) for _, _, y in const]),
                  "robot_joint_bounds": int(np.isfinite(lbx).sum())}
    build_s = time.perf_counter() - t0

    # -- the same problem? ------------------------------------------------------------------
    m = doc["models"]
    I3, z3 = np.eye(3), np.zeros(3)
    tr = m["t_table_robot"]
    res["check_fk_vs_pinocchio_max_abs"] = {
        "human": check_model(m["human"], pin_model(m["human_urdf"], True), I3, z3, 5, rng),
        "robot": check_model(m["robot"], pin_model(m["robot_urdf"], False), mat(tr["R"]), np.array(tr["p"]), 5, rng),
        **{o["name"]: check_model(o["model"], pin_model(o["urdf"], False), I3, z3, 1, rng) for o in m["objects"]},
    }
    x_init = nlp.x_of_states(doc["initial_states"])
    x_ours = nlp.x_of_states(doc["ours"]["final_states"])
    y_exp0 = np.array([np.nan if b["y_initial"][r] is None else b["y_initial"][r] for b, r, _ in nlp.rows])
    y_exp1 = np.array([np.nan if b["y_ours"][r] is None else b["y_ours"][r] for b, r, _ in nlp.rows])
    y0, y1 = np.array(all_y(x_init)).ravel(), np.array(all_y(x_ours)).ravel()
    c_init = [float(v) for v in cost(x_init)]
    c_ours = [float(v) for v in cost(x_ours)]
    o = doc["ours"]
    res["check_rows_vs_export_max_abs"] = {"initial_state": float(np.nanmax(np.abs(y0 - y_exp0))),
                                           "our_solution": float(np.nanmax(np.abs(y1 - y_exp1)))}
    res["check_cost_vs_export_rel"] = {
        "initial_c1": abs(c_init[1] - o["initial"]["c1"]) / max(abs(o["initial"]["c1"]), 1e-12),
        "initial_c2": abs(c_init[2] - o["initial"]["c2"]) / max(abs(o["initial"]["c2"]), 1e-12),
        "ours_c1": abs(c_ours[1] - o["final"]["c1"]) / abs(o["final"]["c1"]),
        "ours_c2": abs(c_ours[2] - o["final"]["c2"]) / abs(o["final"]["c2"]),
    }
    res["initial"] = {"c": c_init[0], "c1": c_init[1], "c2": c_init[2], "max_error_ratio": error_ratio(nlp.rows, y0)}
    res["ours"] = {
        "solve_ms": stats(o["solve_ms"]), "iterate_ms": stats(o["iterate_ms"]),
        "iterations": o["iterations"], "converged": o["converged"],
        "c": o["final"]["c"], "c1": o["final"]["c1"], "c2": o["final"]["c2"],
        "max_error_ratio": o["final"]["max_error_ratio"],
        "max_error_ratio_recomputed": error_ratio(nlp.rows, y1),
    }
    # Our solve under the paper's hierarchy (eq. 8; older exports lack it), its cost and rows
    # evaluated again by CasADi at its solution.
    if "ours_paper" in doc:
        op = doc["ours_paper"]
        x_paper = nlp.x_of_states(op["final_states"])
        c_paper = [float(v) for v in cost(x_paper)]
        res["ours_paper"] = {
            "solve_ms": stats(op["solve_ms"]), "iterations": op["iterations"], "converged": op["converged"],
            "c": op["final"]["c"], "c1": op["final"]["c1"], "c2": op["final"]["c2"],
            "max_error_ratio": op["final"]["max_error_ratio"],
            "max_error_ratio_recomputed": error_ratio(nlp.rows, np.array(all_y(x_paper)).ravel()),
            "c_recomputed": c_paper[0], "c2_recomputed": c_paper[2],
        }

    # -- IPOPT ---------------------------------------------------------------------------------
    t1 = time.perf_counter()
    opts = {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes"}
    solver = ca.nlpsol("ipopt", "ipopt", {"x": nlp.x, "f": nlp.c, "g": g}, opts)
    setup_s = time.perf_counter() - t1
    times, sol, st, outcomes = [], None, None, []
    for _ in range(repeats):
        t = time.perf_counter()
        sol = solver(x0=x_init, lbg=lbg, ubg=ubg, lbx=lbx, ubx=ubx)
        times.append((time.perf_counter() - t) * 1e3)
        st = solver.stats()
        outcomes.append([st["return_status"], int(st["iter_count"]), float(sol["f"])])
    x_ip = np.array(sol["x"]).ravel()
    c_ip = [float(v) for v in cost(x_ip)]
    y_ip = np.array(all_y(x_ip)).ravel()
    res["ipopt"] = {
        "options": "CasADi defaults: tol 1e-8, constr_viol_tol 1e-4, max_iter 3000, MUMPS, exact Hessian (SX AD)",
        "build_nlp_s": build_s, "nlpsol_setup_s": setup_s,
        "solve_ms": stats(times), "iterations": int(st["iter_count"]), "status": st["return_status"],
        "success": bool(st["success"]), "outcome_per_repeat": outcomes,
        "t_wall_nlp_functions_ms": 1e3 * sum(v for k, v in st.items() if k.startswith("t_wall_nlp_")),
        "c": c_ip[0], "c1": c_ip[1], "c2": c_ip[2], "max_error_ratio": error_ratio(nlp.rows, y_ip),
    }
    def moved(dx):
        """Largest change of a joint (rad or m) and of an object position (m); object rotations are
        left out: the glass's turn about its own vertical axis is free (no row or cost term depends
        on it: the hand grasps it around that axis), so IPOPT may move it anywhere."""
        joints = [c for (k, b, d), c in nlp.cols.items() if b in ("human", "robot")]
        pos = [c for (k, b, d), c in nlp.cols.items() if b.startswith("object:") and d < 3]
        return {"joints": float(np.abs(dx[joints]).max()), "object_positions_m": float(np.abs(dx[pos]).max()) if pos else 0.0}

    def solve_once(solver_, x0, lbg_, ubg_):
        """One IPOPT solve from x0: its time, iterations, status, costs and constraint error."""
        t = time.perf_counter()
        sol_ = solver_(x0=x0, lbg=lbg_, ubg=ubg_, lbx=lbx, ubx=ubx)
        ms = (time.perf_counter() - t) * 1e3
        st_ = solver_.stats()
        x = np.array(sol_["x"]).ravel()
        c = [float(v) for v in cost(x)]
        return x, {"solve_ms": ms, "iterations": int(st_["iter_count"]), "status": st_["return_status"],
                   "c": c[0], "c1": c[1], "c2": c[2],
                   "max_error_ratio": error_ratio(nlp.rows, np.array(all_y(x)).ravel())}

    # IPOPT started from our solution: is ours a local minimum of the NLP (up to our tolerances)?
    x2, res["ipopt_from_ours"] = solve_once(solver, x_ours, lbg, ubg)
    res["ipopt_from_ours"]["max_step_from_ours"] = moved(x2 - x_ours)
    # The same NLP with the constant rows kept (as exported), one solve.
    gc, lbgc, ubgc = gsys(bounded)
    solver_c = ca.nlpsol("ipopt_c", "ipopt", {"x": nlp.x, "f": nlp.c, "g": gc}, opts)
    _, res["ipopt_with_constant_rows"] = solve_once(solver_c, x_init, lbgc, ubgc)
    gi = nlp.objects.index("glass")
    cg = nlp.cols[(2, "object:glass", 0)]
    p0 = np.array(doc["initial_states"][2]["objects"][gi]["p"])
    res["ours"]["glass_at_pour_m"] = doc["ours"]["final_states"][2]["objects"][gi]["p"]
    res["ipopt"]["glass_at_pour_m"] = [float(v) for v in p0 + x_ip[cg:cg + 3]]
    res["ratio_ipopt_over_ours_solve_median"] = res["ipopt"]["solve_ms"]["median"] / res["ours"]["solve_ms"]["median"]
    return res


def fmt(v, d=3):
    return f"{v:.{d}f}"


def write_md(doc, path):
    L = []
    a = L.append
    a("# The linear pour: our TCC solver against CasADi + IPOPT\n")
    a(f"Generated by `{doc['command']}` ({doc['date']}, {doc['machine']}; CasADi {doc['casadi']}, "
      f"Pinocchio {doc['pinocchio']}). Both solvers run in the same invocation, one sample after the other, "
      "from the same initial guess (keyframes 1–4 = the sensed posture, objects where they were measured, "
      "the robot at home). Times are medians over repeated solves with min–max; ours is one Rust process "
      "(`tcc-solver export`, building the solver plus its iterations), IPOPT's is the `nlpsol` call (the "
      "symbolic construction and `nlpsol` set-up are listed apart).\n")
    a("## Same problem?\n")
    a("| sample | FK vs Pinocchio, human / robot / objects (max abs) | rows at our initial state vs export | rows at our solution vs export | c₁, c₂ at our solution vs ours (rel) |")
    a("|---|---|---|---|---|")
    for s in doc["samples"]:
        f = s["check_fk_vs_pinocchio_max_abs"]
        objs = max(v for k, v in f.items() if k not in ("human", "robot"))
        r, c = s["check_rows_vs_export_max_abs"], s["check_cost_vs_export_rel"]
        a(f"| {s['sample']} | {f['human']:.1e} / {f['robot']:.1e} / {objs:.1e} | {r['initial_state']:.1e} | "
          f"{r['our_solution']:.1e} | {c['ours_c1']:.1e}, {c['ours_c2']:.1e} |")
    a("")
    n = doc["samples"][0]["nlp"]
    a(f"NLP: {n['variables']} variables (our unknowns, in our column order), {n['constraints']} interval "
      f"constraints (our {n['rows_total']} rows less {n['rows_unbounded_dropped']} with both bounds infinite), "
      f"{n['robot_joint_bounds']} variable bounds (the robot's joints). Dropped as constants: "
      f"{', '.join(n['rows_constant_dropped'])} (tasks of keyframe 1 on the bottle and the glass, which are "
      f"constants there; all satisfied, largest error ratio {n['rows_constant_max_error_ratio']:.1e}).\n")
    a("## Results\n")
    a("| sample | ours: ms (min–max) | ours: iterations | IPOPT: ms (min–max) | IPOPT: of which CasADi evaluations, ms | IPOPT: iterations | IPOPT / ours | ours c₂ | IPOPT c₂ | ours c₁ | IPOPT c₁ | ours c | IPOPT c | ours err/tol | IPOPT err/tol | IPOPT status |")
    a("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for s in doc["samples"]:
        o, i = s["ours"], s["ipopt"]
        a(f"| {s['sample']} | {fmt(o['solve_ms']['median'], 1)} ({fmt(o['solve_ms']['min'], 1)}–{fmt(o['solve_ms']['max'], 1)}) | "
          f"{o['iterations']} | {fmt(i['solve_ms']['median'], 0)} ({fmt(i['solve_ms']['min'], 0)}–{fmt(i['solve_ms']['max'], 0)}) | "
          f"{fmt(i['t_wall_nlp_functions_ms'], 0)} | {i['iterations']} | {s['ratio_ipopt_over_ours_solve_median']:.1f}× | {fmt(o['c2'], 4)} | {fmt(i['c2'], 4)} | "
          f"{fmt(o['c1'], 3)} | {fmt(i['c1'], 3)} | {fmt(o['c'], 4)} | {fmt(i['c'], 4)} | "
          f"{o['max_error_ratio']:.1e} | {i['max_error_ratio']:.1e} | {i['status']} |")
    a("")
    a("c = w₁ c₁ + w₂ c₂ with w₁ = 0.1, w₂ = 1 (the scenario's weights); err/tol = the largest row error over "
      "its tolerance (≤ 1: every row within 1 mm / 0.25° / 0.5°).\n")
    if all("ours_paper" in s for s in doc["samples"]):
        a("Both of our hierarchies (`SolverConfig::hierarchy`, `shared/tcc/README.md`) on the same problems: projected "
          "(the default, the columns above) and the paper's eq. 8; their c₂ and err/tol recomputed by CasADi at each "
          "solution (CasADi's c₂ in brackets):\n")
        a("| sample | projected: ms, iterations | projected c₂ | paper: ms, iterations | paper c₂ (CasADi) | paper c | paper err/tol (CasADi) | IPOPT c₂ | IPOPT status |")
        a("|---|---|---|---|---|---|---|---|---|")
        for s in doc["samples"]:
            o, q, i = s["ours"], s["ours_paper"], s["ipopt"]
            a(f"| {s['sample']} | {fmt(o['solve_ms']['median'], 1)}, {o['iterations']} | {fmt(o['c2'], 4)} | "
              f"{fmt(q['solve_ms']['median'], 1)}, {q['iterations']} | {fmt(q['c2'], 4)} ({fmt(q['c2_recomputed'], 4)}) | "
              f"{fmt(q['c'], 4)} | {q['max_error_ratio']:.1e} ({q['max_error_ratio_recomputed']:.1e}) | {fmt(i['c2'], 4)} | {i['status']} |")
        a("")
    a("IPOPT started from our solution (does it find a lower c next to ours?). With CasADi's defaults IPOPT "
      "does not hold a start at a solution: it restarts the barrier at mu_init = 0.1, without multipliers, and "
      "pushes the robot's joints off their bounds, so it can also wander off from there:\n")
    a("| sample | iterations | ms | c | c₂ | c₁ | err/tol | largest change: joint (rad), object position (m) |")
    a("|---|---|---|---|---|---|---|---|")
    for s in doc["samples"]:
        w = s["ipopt_from_ours"]
        a(f"| {s['sample']} | {w['iterations']} | {fmt(w['solve_ms'], 0)} | {fmt(w['c'], 4)} | {fmt(w['c2'], 4)} | "
          f"{fmt(w['c1'], 3)} | {w['max_error_ratio']:.1e} | {w['max_step_from_ours']['joints']:.1e}, "
          f"{w['max_step_from_ours']['object_positions_m']:.1e} |")
    a("")
    a("The glass's place for the pour (the robot's intervention), table frame, m:\n")
    a("| sample | ours | IPOPT |")
    a("|---|---|---|")
    for s in doc["samples"]:
        a(f"| {s['sample']} | " + ", ".join(fmt(v) for v in s["ours"]["glass_at_pour_m"]) + " | "
          + ", ".join(fmt(v) for v in s["ipopt"]["glass_at_pour_m"]) + " |")
    a("")
    n = doc["samples"][0]["nlp"]
    a(f"The NLP as exported, with the {len(n['rows_constant_dropped'])} constant rows kept "
      "(zero rows in the constraint Jacobian; one solve per sample, CasADi defaults):\n")
    a("| sample | iterations | ms | status | c | c₂ | err/tol |")
    a("|---|---|---|---|---|---|---|")
    for s in doc["samples"]:
        w = s["ipopt_with_constant_rows"]
        a(f"| {s['sample']} | {w['iterations']} | {fmt(w['solve_ms'], 0)} | {w['status']} | {fmt(w['c'], 4)} | "
          f"{fmt(w['c2'], 4)} | {w['max_error_ratio']:.1e} |")
    a("")
    a("Summary: " + doc["summary"] + "\n")
    a("## What differs between the two formulations\n")
    for d in doc["differences"]:
        a(f"- {d}")
    a("")
    Path(path).write_text("\n".join(L))


DIFFERENCES = [
    "**Hierarchy vs one NLP.** Ours is hierarchical: a Levenberg–Marquardt step on the violated/active "
    "interval rows (primary), and the gradient of c = w₁c₁ + w₂c₂ projected into their null space "
    "(secondary). The NLP is `min c s.t. lo ≤ g ≤ hi`. Both aim at the same constrained minimum (our S "
    "selection masks nothing that c₂ depends on: c₂ depends only on human joints, which are all selected), "
    "but ours stops when every row is within its tolerance and c is stationary (relative change < 1e-6 over "
    "3 iterations), not on a KKT test; IPOPT stops on its scaled KKT error (tol 1e-8) with rows satisfied to "
    "constr_viol_tol 1e-4 or better.",
    "**Row tolerances.** Our solution may leave rows up to their tolerance (1 mm, 0.0044 in cosine, 0.5° "
    "in rotation) outside their interval while it optimises c (a trial may drift to half the tolerance); "
    "IPOPT's solution meets them to ~1e-8. A slightly lower c for ours can come from that slack.",
    "**Object orientation chart.** Ours applies each step on the manifold (R ← exp(δθ)·R, a new chart "
    "every iteration); the NLP uses one chart around the initial guess, R = exp(δθ)·R₀ (same feasible set "
    "for rotations below π; the poured bottle turns at most ~2.4 rad). Only the path differs.",
    "**Robot joint limits.** Ours clamps the robot's joints to their limits after each step; the NLP has "
    "them as variable bounds (interior point). Human joint limits are soft in both (the barrier in c₁ and "
    "the ×10 violation penalty in the posture term, same formulas), no bounds.",
    "**Smoothness.** The barrier and the posture's limit violation are C¹ (quadratic from the border): "
    "the same in both, but IPOPT's exact Hessian jumps there; ours uses a Gauss–Newton diagonal "
    "(motion, barrier, posture) as the metric of the secondary step, not the Hessian.",
    "**Rows that constrain nothing.** Chained task rows with both bounds infinite (in the last keyframe: "
    "the feet's and cane tip's x/y and the soles' heading) are dropped from the NLP; ours carries them "
    "with weight 0 (never active).",
    "**Constant rows.** Rows that depend on no unknown (keyframe 1's on-table rows of the bottle and the "
    "glass, both constants there) are dropped from the main NLP: they hold at their constant value. Ours "
    "keeps them as zero Jacobian rows, harmless for a damped least-squares step. For IPOPT they make the "
    "constraint Jacobian rank deficient, which changes its regularisation and so its path: the last table "
    "solves the NLP with them kept, and the outcome changes per sample in both directions (see the summary).",
    "**Derivatives and evaluation.** Ours: analytic row Jacobians and cost gradient, compiled Rust, sparse "
    "Cholesky of the normal matrix (faer). IPOPT: CasADi's SX expression graphs, evaluated by CasADi's "
    "virtual machine (no code generation), exact Hessian of the Lagrangian by automatic differentiation, "
    "MUMPS. So the time ratio mixes the algorithms with the evaluation engine.",
    "**Same start, possibly different local minima.** Both start from the same guess; the problem is "
    "non-convex (the glass's place, the arm's posture), so they can end in different local minima; the "
    "run from our solution tells whether IPOPT finds a lower c right next to ours.",
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tcc-bin", default="target/release/tcc-solver")
    ap.add_argument("--calibration", default="calibration")
    ap.add_argument("--samples", type=int, nargs="+", default=[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", default="docs/bench")
    ap.add_argument("--seed", type=int, default=3)
    a = ap.parse_args()
    rng = np.random.default_rng(a.seed)
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for s in a.samples:
            doc = export(a.tcc_bin, a.calibration, s, a.repeats, os.path.join(tmp, f"linear_pour_{s}.json"))
            r = run_sample(doc, a.repeats, rng)
            o, i = r["ours"], r["ipopt"]
            print(f"sample {s}: ours {o['solve_ms']['median']:.1f} ms, {o['iterations']} it, c2 {o['c2']:.4f}, c1 {o['c1']:.3f}, "
                  f"err/tol {o['max_error_ratio']:.1e} | IPOPT {i['solve_ms']['median']:.0f} ms, {i['iterations']} it, "
                  f"c2 {i['c2']:.4f}, c1 {i['c1']:.3f}, err/tol {i['max_error_ratio']:.1e}, {i['status']} | "
                  f"checks fk {max(r['check_fk_vs_pinocchio_max_abs'].values()):.1e}, "
                  f"rows {max(r['check_rows_vs_export_max_abs'].values()):.1e}, "
                  f"cost {max(r['check_cost_vs_export_rel'].values()):.1e}", flush=True)
            results.append(r)
    ratios = [r["ratio_ipopt_over_ours_solve_median"] for r in results]
    good = [r for r in results if r["ipopt"]["success"]]
    bad = [r for r in results if not r["ipopt"]["success"]]
    pct = lambda v: f"{100 * v:+.2f} %"  # noqa: E731
    summary = (f"IPOPT, from our initial guess with CasADi's defaults, converged on {len(good)} of {len(results)} samples"
               + (" (" + "; ".join(f"sample {r['sample']}: {r['ipopt']['status']} after {r['ipopt']['iterations']} "
                                   f"iterations, largest row error {r['ipopt']['max_error_ratio']:.0f}× its tolerance"
                                   for r in bad) + ")" if bad else "")
               + f"; ours converged on {sum(r['ours']['converged'] for r in results)}. IPOPT's solve took "
               f"{np.median(ratios):.0f}× ours (median of the per-sample ratios of medians, range {min(ratios):.0f}–"
               f"{max(ratios):.0f}×, failed solves included).")
    if good:
        dc2 = [(r["ipopt"]["c2"] - r["ours"]["c2"]) / r["ours"]["c2"] for r in good]
        dc = [(r["ipopt"]["c"] - r["ours"]["c"]) / r["ours"]["c"] for r in good]
        summary += (f" Where it converged, its final c₂ was above ours by {pct(min(dc2))} to {pct(max(dc2))} "
                    f"and its c by {pct(min(dc))} to {pct(max(dc))} (samples "
                    + ", ".join(str(r["sample"]) for r in good) + "): a different local minimum from the same start.")
    differing = [r["sample"] for r in results if len({(o[0], o[1]) for o in r["ipopt"]["outcome_per_repeat"]}) > 1]
    summary += (f" IPOPT's status and iteration count were the same in all {len(results[0]['ipopt']['outcome_per_repeat'])} repeats of "
                "every sample (deterministic within a run)." if not differing else
                " IPOPT's status or iteration count differed between repeats of the same solve from the same start on "
                f"samples {', '.join(map(str, differing))} (`outcome_per_repeat` in the JSON).")
    if all("ours_paper" in r for r in results):
        dp = [(r["ours_paper"]["c2"] - r["ours"]["c2"]) / r["ours"]["c2"] for r in results]
        its = [(r["ours"]["iterations"], r["ours_paper"]["iterations"]) for r in results]
        summary += (f" Our paper hierarchy (eq. 8) converged on {sum(r['ours_paper']['converged'] for r in results)} of "
                    f"{len(results)} samples in {', '.join(str(b) for _, b in its)} iterations (projected: "
                    f"{', '.join(str(a_) for a_, _ in its)}), its c₂ {pct(min(dp))} to {pct(max(dp))} from the projected one's.")
    lower = []
    for r in results:
        cands = [(r[k]["c2"], k) for k in ("ipopt", "ipopt_with_constant_rows")
                 if r[k]["status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level") and r[k]["max_error_ratio"] <= 1]
        if cands and min(cands)[0] < r["ours"]["c2"]:
            lower.append(f"sample {r['sample']}: {min(cands)[1]} c₂ {min(cands)[0]:.4f} against ours {r['ours']['c2']:.4f}")
    wc = [r for r in results if r["ipopt_with_constant_rows"]["status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")]
    summary += (f" With the constant rows kept IPOPT converged on {len(wc)} of {len(results)} samples"
                f" ({', '.join(str(r['sample']) for r in wc)}), a different set. A feasible IPOPT solution with a lower c₂ "
                "than ours: " + ("; ".join(lower) if lower else "none") + ".")
    ok_from = [r for r in results if r["ipopt_from_ours"]["status"] == "Solve_Succeeded"
               and r["ipopt_from_ours"]["max_error_ratio"] <= 1]
    if ok_from:
        d = [(r["ipopt_from_ours"]["c"] - r["ours"]["c"]) / r["ours"]["c"] for r in ok_from]
        summary += (f" Started from our solution IPOPT converged on {len(ok_from)} of {len(results)} samples, to a c "
                    f"{pct(min(d))} to {pct(max(d))} from ours: ours lies next to a KKT point of the NLP there.")
    out = {
        "command": " ".join([Path(sys.argv[0]).as_posix()] + sys.argv[1:]),
        "date": time.strftime("%Y-%m-%d"),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "casadi": ca.__version__, "pinocchio": pin.__version__,
        "summary": summary, "differences": DIFFERENCES, "samples": results,
    }
    Path(a.out).mkdir(parents=True, exist_ok=True)
    Path(a.out, "casadi.json").write_text(json.dumps(out, indent=1))
    write_md(out, Path(a.out, "casadi.md"))
    print(summary)
    print(f"wrote {Path(a.out, 'casadi.json')} and {Path(a.out, 'casadi.md')}")


if __name__ == "__main__":
    main()
