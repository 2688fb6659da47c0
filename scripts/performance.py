#!/usr/bin/env python3
"""Writes docs/PERFORMANCE.md from the bench outputs in docs/bench/ (called by scripts/bench.sh).

Plain python3, standard library only. Every number in the report is read from a file (the bench
JSONs, docs/bench/live/runs/run*.json or docs/bench/live/report.json when present, docs/GUIDE.md's Results
for the test-only figures, the paper for its own figures); a missing file gives "not measured (... absent)",
not a failure, and a bench JSON in an older layout (without the spreads) gives its medians with "median only".
Usage: python3 scripts/performance.py [--bench-dir docs/bench] [--out docs/PERFORMANCE.md]
"""
import argparse
import datetime
import math
import os
import re
import statistics

from perf_common import (  # noqa: E402 (scripts/ is on sys.path when run as a script)
    ROOT,
    SPREAD_NONE,
    GAPS,
    rel,
    load,
    missing,
    written,
    ok,
    div,
    n,
    r,
    ni,
    spread,
    table,
    cpu,
    paper_figures,
    guide_results,
    IT,
    CV,
    it_ms,
    conv_ms,
    per_kf,
    per_trial,
    vs_paper,
)
from perf_live import section_live  # noqa: E402
from perf_parts import (  # noqa: E402
    section_ipc,
    section_kinematics,
    section_perception,
    section_robot,
    section_ros2,
    section_skeleton,
)
from perf_variants import section_variants  # noqa: E402


def section_solver(bench, paper):
    d, src = load(bench, "solver.json")
    parts, psrc = load(bench, "solver_parts.json")
    out = ["## 1. Solver\n"]
    if d is None:
        return missing("Solver", src, out)
    # Cases without a hierarchy field come from runs before the paper's hierarchy existed.
    case = {(c["scenario"], c["backend"]): c for c in d if c.get("hierarchy", "projected") == "projected"}
    new = "iteration_ms_p10" in d[0] and "convergence_ms_min" in d[0]
    out.append("Per case: every iteration of every sample timed (median and %s over the pooled iterations); time to converge is the median%s "
               "over the converged samples (\"–\" when none converged). One thread.\n" % (
                   "p10–p90" if "iteration_ms_p10" in d[0] else "p90", " and min–max" if "convergence_ms_min" in d[0] else "")
               + ("" if "convergence_ms_min" in d[0] else "Convergence: %s.\n" % SPREAD_NONE))
    rows, lp = [], case.get(("linear_pour", "sparse"))
    for name in ("linear_pour", "tree_mug", "divergent_tree", "milk_mug"):
        c = case.get((name, "sparse"))
        if not c:
            continue
        rows.append((name, c["keyframes"], c["branches"], c["variables"], c["rows"], it_ms(c), conv_ms(c), ni(c["iterations_to_converge"]),
                     "%d/%d" % (c["converged"], c["samples"]), vs_paper(paper, "it", c["iteration_ms_median"]), vs_paper(paper, "conv", c["convergence_ms_median"])))
    out.append("### The paper's scenarios against the paper's figures\n")
    out.append(table(["scenario", "keyframes", "branches", "variables", "rows", IT, CV, "iterations", "converged",
                      "paper / ours, iteration (medians)", "paper / ours, converge (medians)"], rows))
    out.append(src + (" Paper: %d–%d ms per iteration, %.0f–%.0f s to converge, from %s.\n" % (
        paper["it"][0], paper["it"][1], paper["conv"][0] / 1e3, paper["conv"][1] / 1e3, paper["src"]) if paper else " Paper figures: not found.\n"))
    name, cores, mhz = cpu()
    if paper and lp:
        clock, src_date = (mhz / 1e3 if mhz else None), re.sub(r".*\(written ([0-9-]+)\).*", r"written \1", src)
        out.append("**Where we stand against the paper.** On the linear pour (the paper's live pour scenario) one iteration takes "
                   "%s ms (median%s) against the paper's %d–%d ms, and convergence %s ms (median%s over %d converged "
                   "samples) against %.0f–%.0f s: %s faster per iteration, %s faster to converge (medians). **This comparison is across machines and "
                   "implementations**: the paper's figures were measured on a %s at %.1f GHz (Rcs, C++, in the interactive system), not here; ours on "
                   "the 2-core machine of the solver bench's run (%s), which the bench does not record (this report is written on %s, %s logical cores%s). "
                   "The paper does not state its problem size, nor what its iteration time includes. Clock is a poor proxy across CPU generations "
                   "(%s: the paper's %.1f GHz against %.2f GHz here), so no correction is applied: there is no same-machine ratio against the paper.\n" % (
                       it_ms(lp), " (p10–p90)" if "iteration_ms_p10" in lp else "", paper["it"][0], paper["it"][1], conv_ms(lp, ""),
                       " (min–max)" if "convergence_ms_min" in lp else "", lp["converged"],
                       paper["conv"][0] / 1e3, paper["conv"][1] / 1e3, vs_paper(paper, "it", lp["iteration_ms_median"]),
                       vs_paper(paper, "conv", lp["convergence_ms_median"]), paper["cpu"], paper["ghz"], src_date,
                       name, cores, ", %.2f GHz" % clock if clock else "", r(paper["ghz"] / clock) if clock else "(unknown)", paper["ghz"], clock or 0))
    # Scaling in keyframes, per unknown keyframe (keyframe 0 is the measurement).
    chains = sorted((c for c in d if re.fullmatch(r"linear_pour_chain\d+", c["scenario"])), key=lambda c: c["keyframes"])
    pnew = bool(parts) and all(isinstance(p.get("unit_iteration_us"), dict) for p in parts)
    if chains:
        first, last = chains[0], chains[-1]
        base = per_kf(first)
        mean_kf = lambda c: div(c.get("iteration_ms_mean"), c["keyframes"] - 1)
        rows = [(c["scenario"], c["keyframes"], c["variables"], it_ms(c), n(per_kf(c)), r(div(per_kf(c), base)), n(mean_kf(c)),
                 r(div(mean_kf(c), mean_kf(first))), n(c.get("trials_per_iteration")),
                 n(per_trial(c)), conv_ms(c), ni(c["iterations_to_converge"]), "%d/%d" % (c["converged"], c["samples"]),
                 n(c["evaluations_per_iteration"]), n(c["factorizations_per_iteration"])) for c in chains]
        out.append("### Scaling in keyframes (linear chains)\n")
        out.append(table(["case", "keyframes", "variables", IT, "ms per unknown keyframe per iteration (median)", "per unknown keyframe vs %d keyframes" % first["keyframes"],
                          "mean ms per unknown keyframe per iteration", "mean vs %d keyframes" % first["keyframes"],
                          "step trials / it.", "ms per trial per unknown keyframe", CV, "iterations", "converged", "evaluations / it.", "factorisations / it."], rows))
        out.append(src + " Per unknown keyframe: keyframe 0 is the measurement and has no unknowns, so a chain of k keyframes has k − 1; "
                   "per trial = iteration ms median / step trials per iteration / (k − 1).\n")
        samples_known = all(c.get("iteration_ms_median_per_sample") for c in chains)
        exponent_last = None
        if samples_known:
            # Sample s of every chain ran in the same pass (interleaved): ratios per sample.
            def ratios(a, b, f):
                return [f(x, y) for x, y in zip(a["iteration_ms_median_per_sample"], b["iteration_ms_median_per_sample"])]
            grow = lambda a, b: math.log((b["keyframes"] - 1) / (a["keyframes"] - 1))
            rows = []
            for i, c in enumerate(chains):
                vs = ratios(first, c, lambda x, y: (y / (c["keyframes"] - 1)) / (x / (first["keyframes"] - 1)))
                if i:
                    p = chains[i - 1]
                    ex = ratios(p, c, lambda x, y: math.log(y / x) / grow(p, c))
                    med = math.log(c["iteration_ms_median"] / p["iteration_ms_median"]) / grow(p, c)
                    cell = "%.2f (%.2f–%.2f)" % (med, min(ex), max(ex))
                    exponent_last = (med, min(ex), max(ex), p["keyframes"], c["keyframes"])
                else:
                    cell = "–"
                rows.append((c["keyframes"], "%s–%s" % (r(min(vs)), r(max(vs))), cell))
            out.append(table(["keyframes", "per unknown keyframe vs %d keyframes, per sample (min–max)" % first["keyframes"],
                              "growth exponent from the next shorter chain: medians (per sample min–max)"], rows))
            out.append(src + " Exponent ln(T₂/T₁) / ln(u₂/u₁) for iteration times T and unknown keyframes u: 1 is linear; per sample = that sample's "
                       "median iteration, sample s of every chain measured in the same pass.\n")
        worst, trial = div(per_kf(last), base), div(per_trial(last), per_trial(first))
        longest = max(parts, key=lambda p: p["keyframes"]) if pnew else None
        unit = spread(longest, "unit_iteration_vs_shortest", fmt=r) if longest else None
        fill = ""
        if longest and len(parts) > 1:
            later = [p["factor_entries_per_unknown_keyframe"] for p in parts if p["keyframes"] >= parts[1]["keyframes"]]
            fill = "; the Cholesky factor holds %s entries per unknown keyframe at %d keyframes and %s–%s from %d keyframes on (%s at %d)" % (
                n(parts[0]["factor_entries_per_unknown_keyframe"]), parts[0]["keyframes"], n(min(later)), n(max(later)), parts[1]["keyframes"],
                r(div(longest["factor_entries_per_unknown_keyframe"], parts[0]["factor_entries_per_unknown_keyframe"])), longest["keyframes"])
        t0, t1 = first.get("trials_per_iteration"), last.get("trials_per_iteration")
        why = ("The fixed work of one trial grows less per unknown keyframe (the factor's fill at the short chain's ends and the factorisation's time "
               "per entry; see the parts below); whole iterations grow more because the "
               "step trials per iteration (one global secondary step size, halved until the whole problem accepts it) grow with the chain. "
               if unit and ok(t0) and ok(t1) and t1 > t0 and ok(trial) and ok(worst) and trial < worst else "")
        conv_last = last["convergence_ms_median"]
        # One criterion for the verdict and the gaps: the growth between the two longest chains if
        # measured per sample, else the ratio of the longest chain to the shortest.
        near_linear = exponent_last[0] <= 1.1 if exponent_last else not (ok(worst) and worst > 1.1)
        out.append("%s: an iteration costs %s per unknown keyframe at %d keyframes what it costs at %d (1× would be linear: %s against %s ms). "
                   "Per step trial it costs %s ms per unknown keyframe at %d keyframes and %s at %d (%s), while the trials per iteration go from %s to %s. "
                   "%s%sConvergence at %d keyframes takes %s ms%s.\n" % (
                       "Near linear" if near_linear else "Not linear",
                       r(worst), last["keyframes"], first["keyframes"], n(per_kf(last)), n(base),
                       n(per_trial(first)), first["keyframes"], n(per_trial(last)), last["keyframes"], r(trial), n(t0), n(t1),
                       "The fixed work of one trial (one of each part below, solver_parts.json) per unknown keyframe at %d keyframes is %s that at %d "
                       "(median (min–max) of the per-round ratios)%s. " % (longest["keyframes"], unit, parts[0]["keyframes"], fill) if unit else "", why,
                       last["keyframes"], conv_ms(last, ""), (", %s the paper's %.0f–%.0f s for its (smaller) problem" % (
                           "beyond" if conv_last > paper["conv"][1] else "within", paper["conv"][0] / 1e3, paper["conv"][1] / 1e3)) if paper and ok(conv_last) else ""))
        if exponent_last:
            med, lo, hi, k1, k2 = exponent_last
            out.append("Between the two longest chains (%d and %d keyframes) the iteration time grows with exponent %.2f (medians; %.2f–%.2f per "
                       "sample; 1 is linear).\n" % (k1, k2, med, lo, hi))
        work, wsrc = load(bench, "solver_work.json")
        counted = None
        if work and len(work) > 1:
            w0, w1 = work[0], work[-1]
            counted = (div(w1["unit_instructions_per_unknown_keyframe"], w0["unit_instructions_per_unknown_keyframe"]),
                       div(w1["solve_instructions_per_unknown_keyframe_per_iteration"], w0["solve_instructions_per_unknown_keyframe_per_iteration"]))
            out.append("**Counted work** (`tcc-solver work` under cachegrind, deterministic): per unknown keyframe a unit iteration executes %s "
                       "instructions at %d keyframes and %s at %d (%s; %s from %d keyframes on); a solve iteration (the mean over the first %d iterations "
                       "of one solve, trials, second-order corrections and any second factorisation included) %s and %s (%s). The simulated L2 (2 MiB) "
                       "misses per unknown keyframe of the unit iteration: %s at %d keyframes, %s at %d%s. %s\n" % (
                           n(w0["unit_instructions_per_unknown_keyframe"]), w0["keyframes"], n(w1["unit_instructions_per_unknown_keyframe"]),
                           w1["keyframes"], r(counted[0]), r(div(w1["unit_instructions_per_unknown_keyframe"], work[1]["unit_instructions_per_unknown_keyframe"])),
                           work[1]["keyframes"], max(w["solve_iterations"] for w in work),
                           n(w0["solve_instructions_per_unknown_keyframe_per_iteration"]), n(w1["solve_instructions_per_unknown_keyframe_per_iteration"]),
                           r(counted[1]), n(w0["unit_l2_misses_per_unknown_keyframe"]), w0["keyframes"],
                           n(w1["unit_l2_misses_per_unknown_keyframe"]), w1["keyframes"],
                           ": per unknown keyframe the work of an iteration's parts grows by at most 10 % over the chains, so a larger growth of their wall time "
                           "lies beside the work (memory: the factor and H outgrow one core's L2; the evicted sequence below says how much of it is L2)"
                           if ok(counted[0]) and counted[0] <= 1.1 else
                           ": the work itself grows by more than 10 % per keyframe", wsrc))
        else:
            GAPS.append(("Solver", "the chains' work is not counted (%s)" % wsrc))
        if not near_linear or (ok(worst) and worst > 1.1):
            GAPS.append(("Solver", "%swhole iterations cost %s per unknown keyframe at %d keyframes what they cost at %d in wall time (medians%s); "
                         "%sthe step trials per iteration from %s to %s%s" % (
                             "near linear between the two longest chains, but " if near_linear else "not linear: ",
                             r(worst), last["keyframes"], first["keyframes"],
                             "; growth exponent %.2f between the two longest chains" % exponent_last[0] if exponent_last else "",
                             "the fixed work of one trial %s (solver_parts.json), " % unit if unit else "", n(t0), n(t1),
                             "; counted instructions per unknown keyframe %s (unit iteration) and %s (solve iteration, its own mix of trials), %s; "
                             "the simulated L2 misses per keyframe grow %s" % (
                                 r(counted[0]), r(counted[1]),
                                 "so the growth is mostly beside the work" if counted[0] <= 1.1 else "so the work itself grows",
                                 r(div(work[-1]["unit_l2_misses_per_unknown_keyframe"], work[0]["unit_l2_misses_per_unknown_keyframe"])))
                             if counted and all(ok(x) for x in counted) else "")))
        for c in chains:
            if c["converged"] < c["samples"]:
                GAPS.append(("Solver", "%s converged on %d of %d samples" % (c["scenario"], c["converged"], c["samples"])))
    if pnew:
        cols = (("kinematics_us", "kinematics"), ("rows_and_jacobian_us", "rows + Jacobian"), ("cost_and_gradient_us", "cost + gradient"),
                ("normal_assembly_us", "H assembly"), ("numeric_factorisation_us", "numeric factorisation"), ("solve_us", "solve"),
                ("unit_iteration_us", "unit iteration (one of each)"))
        evicted = all("unit_sequence_evicted_us" in p for p in parts)
        rows = [[p["keyframes"]] + [spread(p, k) for k, _ in cols] + [spread(p, "unit_iteration_vs_shortest", fmt=r)]
                + ([spread(p, "unit_sequence_us"), spread(p, "unit_sequence_vs_shortest", fmt=r),
                    spread(p, "unit_sequence_evicted_us"), spread(p, "unit_sequence_evicted_vs_shortest", fmt=r)] if evicted else [])
                + [n(p["factor_entries_per_unknown_keyframe"])] for p in parts]
        out.append("Where an iteration's time goes, µs per unknown keyframe: each part at the initial guess of one sample, median (min–max) over %d "
                   "rounds that interleave the chain lengths; a unit iteration is one of each part, the fixed work of one step trial; its ratio to "
                   "the shortest chain is taken per round:\n\n" % parts[0]["rounds"])
        out.append(table(["keyframes"] + [h for _, h in cols] + ["unit iteration vs %d keyframes" % parts[0]["keyframes"]]
                         + (["sequence", "sequence vs %d keyframes" % parts[0]["keyframes"], "sequence, L2 evicted",
                             "evicted vs %d keyframes" % parts[0]["keyframes"]] if evicted else [])
                         + ["factor entries per unknown keyframe"], rows))
        out.append(psrc + (" Sequence: the unit iteration timed as one run of its parts, repetitions alternating between a warm start and one "
                           "after %d MiB were written (evicted), so that it starts with none of the problem in the core's L2 (the L3 still "
                           "holds it), as a long chain's parts do." % (parts[0]["evict_bytes"] >> 20) if evicted else "") + "\n")
        drops = []
        for k, h in (("numeric_factorisation_us", "numeric factorisation"), ("unit_iteration_us", "unit iteration")):
            down = [(a, b) for a, b in zip(parts, parts[1:]) if b[k]["median"] < a[k]["median"]]
            if down:
                drops.append("%s %s µs, its drops %s the round-to-round range" % (
                    h, " / ".join(n(p[k]["median"]) for p in parts), "within" if all(b[k]["max"] >= a[k]["min"] for a, b in down) else "outside"))
        if drops:
            GAPS.append(("Solver", "solver_parts.json is not monotone in chain length (medians per unknown keyframe at %s keyframes over %d rounds on a shared "
                         "2-core box: %s)" % (" / ".join(str(p["keyframes"]) for p in parts), parts[0]["rounds"], "; ".join(drops))))
    elif parts:
        cols = ("kinematics_us", "rows_and_jacobian_us", "cost_and_gradient_us", "factorisation_us", "solve_us")
        rows = [[p["keyframes"]] + [n(p.get(k)) for k in cols] + [n(p.get("factor_entries_per_keyframe"))] for p in parts]
        out.append("Where an iteration's time goes, µs per keyframe (older solver_parts.json: %s):\n\n" % SPREAD_NONE)
        out.append(table(["keyframes", "kinematics", "rows + Jacobian", "cost + gradient", "factorisation", "solve", "factor entries per keyframe"], rows))
        out.append(psrc + "\n")
        fac = [p.get("factorisation_us") for p in parts]
        if any(ok(a) and ok(b) and b < a for a, b in zip(fac, fac[1:])):
            GAPS.append(("Solver", "solver_parts.json is not monotone (factorisation per keyframe %s µs at %s keyframes): single unrepeated timings on a shared 2-core box" % (
                " / ".join(n(x) for x in fac), " / ".join(str(p["keyframes"]) for p in parts))))
    out += section_variants(bench)
    # Scaling in branches, per unknown keyframe as for the chains (the trees share keyframe 0, the measurement).
    trees = sorted((c for c in d if re.fullmatch(r"linear_pour_tree\d+", c["scenario"])), key=lambda c: c["branches"])
    if trees and chains:
        b0 = chains[0]
        rows = [(c["scenario"], c["branches"], c["keyframes"], it_ms(c), n(per_kf(c)), r(div(per_kf(c), per_kf(b0))),
                 r(div(c["iteration_ms_median"], b0["iteration_ms_median"])), conv_ms(c), "%d/%d" % (c["converged"], c["samples"])) for c in [b0] + trees]
        out.append("### Scaling in branches (trees of the linear pour)\n")
        out.append(table(["case", "branches", "keyframes", IT, "ms per unknown keyframe per iteration", "per unknown keyframe vs 1 branch",
                          "iteration vs 1 branch", CV, "converged"], rows))
        out.append(src + " The 1-branch row is %s; the branches share keyframe 0 (the measurement), so a tree of k keyframes has k − 1 unknown.\n" % b0["scenario"])
    # Sparse against dense.
    de = case.get(("linear_pour", "dense"))
    if lp and de:
        out.append("### Sparse against dense on the same problem (linear_pour, same run)\n")
        out.append(table(["backend", "samples", IT, CV, "iterations", "converged"],
                         [(c["backend"], c["samples"], it_ms(c), conv_ms(c), ni(c["iterations_to_converge"]), "%d/%d" % (c["converged"], c["samples"])) for c in (lp, de)]))
        out.append(src + " Dense / sparse: %s per iteration, %s to converge (medians). %s\n" % (
            r(div(de["iteration_ms_median"], lp["iteration_ms_median"])), r(div(de["convergence_ms_median"], lp["convergence_ms_median"])),
            "Both run the same %d sampled base poses (seed 7)." % lp["samples"] if de["samples"] == lp["samples"] else
            "The dense case runs %d sampled base poses, the sparse %d (both seed 7), so the ratio is of medians over different sample counts." % (de["samples"], lp["samples"])))
    dense_kf = sorted({c["keyframes"] for c in d if c["backend"] == "dense"})
    if len(dense_kf) < 2:
        GAPS.append(("Solver", "dense against sparse is measured at %s only (no dense scaling)" % ("%d keyframes" % dense_kf[0] if dense_kf else "no size")))
    if new:
        GAPS.append(("Solver", "one bench run: the spreads are within it (iteration p10–p90 over the pooled iterations, convergence min–max over the converged "
                     "samples: %s samples per paper scenario, %s per chain or tree), none across repeated bench runs" % (
                         lp["samples"] if lp else "?", chains[0]["samples"] if chains else "?")))
    else:
        GAPS.append(("Solver", "convergence time has no spread (median over samples only); iteration time has a p90 but no lower percentile; no repeated bench runs"))
    return out, lp


def section_casadi(bench):
    d, src = load(bench, "casadi.json")
    out = ["## 2. A general NLP solver on the same problem (CasADi + IPOPT)\n"]
    if d is None:
        return missing("CasADi", src, out)
    rows, ratios, ok = [], [], 0
    for s in d["samples"]:
        o, i = s["ours"], s["ipopt"]
        ratio = i["solve_ms"]["median"] / o["solve_ms"]["median"]
        ratios.append(ratio)
        ok += bool(i["success"])
        rows.append((s["sample"], "%s (%s–%s)" % (n(o["solve_ms"]["median"]), n(o["solve_ms"]["min"]), n(o["solve_ms"]["max"])), o["iterations"],
                     n(o["iterate_ms"]["median"] / o["iterations"]), "%s (%s–%s)" % (n(i["solve_ms"]["median"]), n(i["solve_ms"]["min"]), n(i["solve_ms"]["max"])),
                     i["iterations"], n(i["solve_ms"]["median"] / i["iterations"]), r(ratio), i["status"], "%.4f / %.4f" % (o["c2"], i["c2"])))
    out.append("Both solvers in the same invocation from the same initial guess (%s; CasADi %s, %s). Times: median (min–max) over %s repeats.\n" % (
        d.get("date", "?"), d.get("casadi", "?"), d.get("machine", "?"), re.search(r"--repeats (\d+)", d.get("command", "")) and re.search(r"--repeats (\d+)", d["command"])[1] or "?"))
    out.append(table(["sample", "ours ms", "ours iterations", "ours ms / iteration (median)", "IPOPT ms", "IPOPT iterations", "IPOPT ms / iteration (median)",
                      "IPOPT / ours", "IPOPT status", "c₂ ours / IPOPT"], rows))
    conv = sum(bool(s["ours"]["converged"]) for s in d["samples"])
    med = statistics.median(ratios)
    out.append(src + " Details, the formulation differences and IPOPT from our solution: `docs/bench/casadi.md`.\n")
    out.append("**Where we stand.** IPOPT's solve takes %s ours (median of the per-sample ratios, range %s–%s, failed solves included); "
               "IPOPT converged on %d of %d samples, ours on %d. The paper has no NLP-solver comparison. The time ratio mixes the algorithm with the "
               "evaluation engine (CasADi's SX virtual machine against compiled Rust).\n" % (r(med), r(min(ratios)), r(max(ratios)), ok, len(ratios), conv))
    return out, (med, min(ratios), max(ratios), ok, len(ratios), conv)


def headline(paper, lp, cas, pin_ratio, perc, ipc, live):
    rows = []
    if lp and paper:
        rows.append(("solver iteration, linear_pour, median (p10–p90)" if "iteration_ms_p10" in lp else "solver iteration, linear_pour", "%s ms" % it_ms(lp),
                     "paper %d–%d ms" % paper["it"], "%s faster (medians)" % vs_paper(paper, "it", lp["iteration_ms_median"]), "no: across machines"))
        rows.append(("solver convergence, linear_pour, median (min–max)" if "convergence_ms_min" in lp else "solver convergence, linear_pour", "%s ms" % conv_ms(lp, ""),
                     "paper %.0f–%.0f s" % (paper["conv"][0] / 1e3, paper["conv"][1] / 1e3), "%s faster (medians)" % vs_paper(paper, "conv", lp["convergence_ms_median"]),
                     "no: across machines"))
    if cas:
        rows.append(("linear pour solve vs CasADi + IPOPT", "converged %d/%d" % (cas[5], cas[4]), "IPOPT converged %d/%d" % (cas[3], cas[4]),
                     "IPOPT takes %s ours (%s–%s)" % (r(cas[0]), r(cas[1]), r(cas[2])), "yes"))
    if pin_ratio and pin_ratio[2]:
        rows.append(("FK + 2 hand Jacobians vs Pinocchio (C++ / Python API)", "%s µs" % n(pin_ratio[0]), "Pinocchio %s / %s µs" % (n(pin_ratio[2]), n(pin_ratio[1])),
                     "ours %s / %s its time" % (r(pin_ratio[3] or pin_ratio[0] / pin_ratio[2]), r(pin_ratio[0] / pin_ratio[1])), "yes"))
    elif pin_ratio:
        rows.append(("FK + 2 hand Jacobians vs Pinocchio (Python API)", "%s µs" % n(pin_ratio[0]), "Pinocchio %s µs" % n(pin_ratio[1]), "ours %s its time" % r(pin_ratio[0] / pin_ratio[1]), "yes"))
    if perc:
        peer = perc.get("pupil")
        ours = "%s / %s ms" % (n(perc["detect_ms_1_thread"]["median"]), n(perc["detect_ms_2_threads"]["median"]))
        if peer:
            rows.append(("tag detection 1280×720, 1 / 2 threads", ours, "pupil-apriltags %s / %s ms" % (n(peer["detect_ms_1_thread"]["median"]), n(peer["detect_ms_2_threads"]["median"])),
                         "ours %s / %s its time" % (r(peer["ours_over_pupil_1_thread"]), r(peer["ours_over_pupil_2_threads"])), "yes"))
        else:
            rows.append(("tag detection 1280×720, 1 / 2 threads", ours, "pupil: not timed", "–", "–"))
    if ipc:
        rows.append(("IPC one-way, all types, %s configuration" % ipc[6] + (" (medians over %d runs; range over the types)" % ipc[4] if ipc[4] > 1 else ""),
                     "p50 %s–%s µs, p99 %s–%s µs" % tuple(n(x) for x in ipc[:4]),
                     "Unix socket p50 %s–%s µs" % (n(ipc[5][0]), n(ipc[5][1])) if ipc[5] else "no peer",
                     "socket p50 / ours %s–%s" % (r(ipc[5][2]), r(ipc[5][3])) if ipc[5] else "–", "yes" if ipc[5] else "–"))
    rows.append(("camera frame → goal", live or "not measured (docs/bench/live/report.json absent)", "paper: not reported", "–", "–"))
    return "## Headlines\n\n" + table(["figure", "ours", "peer / paper", "ratio", "same run?"], rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench-dir", default=os.path.join(ROOT, "docs", "bench"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "PERFORMANCE.md"))
    a = ap.parse_args()
    bench = os.path.abspath(a.bench_dir)
    paper = paper_figures(bench)
    pin, pupil = guide_results()
    name, cores, mhz = cpu()
    solver, lp = section_solver(bench, paper)
    casadi, cas = section_casadi(bench)
    kin, pin_ratio = section_kinematics(bench, pin)
    perc, perc_d = section_perception(bench, pupil)
    ipc, ipc_d = section_ipc(bench)
    skel, _ = section_skeleton(bench)
    robot, _ = section_robot(bench)
    ros2, _ = section_ros2(bench)
    live, live_d = section_live(bench)
    doc = ["# Performance\n",
           "Generated by `scripts/bench.sh` (`scripts/performance.py`) on %s — do not edit by hand.\n" % datetime.date.today().isoformat(),
           "Machine writing this report: %s, %s logical cores%s (each bench ran on the machine of its own run, on the date its source line gives). The paper's figures were measured on a %s at %s GHz and are not "
           "measured here: every comparison with the paper is across machines and implementations. Figures are medians with the spread the bench "
           "records; where a bench records only a median it says so. Ratios against peers are from the same run unless stated.\n" % (
               name, cores, ", %.2f GHz" % (mhz / 1e3) if mhz else "", paper["cpu"] if paper else "?", paper["ghz"] if paper else "?"),
           headline(paper, lp, cas, pin_ratio, perc_d, ipc_d, live_d)]
    doc += solver + casadi + ["## 3. Kinematics, AprilTag detection, IPC, retargeting, robot planning, the ROS 2 edge, end to end\n"]
    for part in (kin, perc, ipc, skel, robot, ros2, live):
        doc += ["#" + part[0]] + part[1:]
    doc.append("## 4. Spreads, same-run ratios, and what is weak or missing\n")
    doc += ["- **%s**: %s." % g for g in GAPS]
    text = "\n".join(doc).replace("\n\n\n", "\n\n") + "\n"
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w", encoding="utf-8") as f:
        f.write(text)
    print("performance: wrote %s" % rel(os.path.abspath(a.out)))


if __name__ == "__main__":
    main()
