"""docs/PERFORMANCE.md's solver variants: the released-row policies (docs/bench/solver_release.json) and the
hierarchies (docs/bench/solver_hierarchy.json), each the same solves under every variant, times relative to
one of them in the same run."""
import statistics

from perf_common import load, div, n, r, table


def variant_section(bench, name, title, key, reference, headers, cells, note):
    """One comparison: a heading, a table with one row per case (`cells(case)` then the time against the
    case of the same scenario whose `key` is `reference`) and the source with `note`; [] if absent."""
    cases, src = load(bench, name)
    if not cases:
        return []
    ref = {c["scenario"]: c["total_ms"] for c in cases if c[key] == reference}
    rows = [tuple(cells(c)) + (r(div(c["total_ms"], ref.get(c["scenario"]))),) for c in cases]
    return ["### %s\n" % title, table(headers + ["time vs %s" % reference], rows), src + " " + note + "\n"]


def section_variants(bench):
    """The policies' and the hierarchies' tables."""
    out = variant_section(
        bench, "solver_release.json", "When released rows take effect (`SolverConfig::release`)", "policy", "AtOnce",
        ["scenario", "policy", "converged", "iterations", "factorisations / it.", "mean c₂ (the solves converged under every policy)"],
        lambda c: (c["scenario"], c["policy"], "%d/%d" % (c["converged"], c["solves"]), c["iterations"],
                   n(div(c.get("factorizations", c.get("factorisations")), c["iterations"])),
                   "%s (%s)" % (n(c.get("c2_mean")), c.get("converged_under_all", "–"))),
        "The same solves under each policy, interleaved, their order rotated (every sampled base pose with and without the "
        "interventions): Afresh decides the released rows afresh and factorises again when it releases one, AtOnce keeps them "
        "and factorises again when the set changes, NextIteration (the default) applies a change from the next iteration on.")
    out += variant_section(
        bench, "solver_hierarchy.json", "The hierarchies (`SolverConfig::hierarchy`)", "hierarchy", "projected",
        ["scenario", "hierarchy", "converged", "iterations (median over the solves converged under both)", "mean c₂", "mean c₁"],
        lambda c: (c["scenario"], c["hierarchy"], "%d/%d" % (c["converged"], c["solves"]),
                   n(statistics.median(c["iterations_per_solve"])) if c["iterations_per_solve"] else "–",
                   n(c.get("c2_mean")), n(c.get("c1_mean"))),
        "The same solves under each hierarchy, interleaved as for the policies: projected (the default) projects c₁ and the "
        "selected c₂ into the null space of the active rows; paper is eq. 8 (c₁ re-projected into the rows' targets, A after P).")
    return out
