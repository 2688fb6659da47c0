"""Shared pieces of scripts/performance.py: loading the bench files, number formatting, spreads,
tables, the machine and the paper's figures. Plain python3, standard library only."""
import datetime
import glob
import json
import os
import subprocess
import re
import statistics

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SPREAD_NONE = "median only; spread not recorded by the bench"
GAPS = []  # (section, what is weak or missing), collected while writing the sections


def rel(path):
    return os.path.relpath(path, ROOT)


def written(*paths):
    """When the newest of `paths` was written: its last commit's date if git holds it unchanged (a
    checkout's file times say when it was checked out), else its file time."""
    dates = []
    for path in paths:
        try:
            changed = subprocess.run(["git", "status", "--porcelain", "--", path], cwd=ROOT, capture_output=True, text=True).stdout.strip()
            committed = subprocess.run(["git", "log", "-1", "--format=%cs", "--", path], cwd=ROOT, capture_output=True, text=True).stdout.strip()
        except OSError:
            changed, committed = "?", ""
        if not changed and committed:
            dates.append(committed)
        else:
            dates.append(datetime.date.fromtimestamp(os.path.getmtime(path)).isoformat())
    return max(dates)


def load(bench, name):
    """(data, source line) or (None, reason) for docs/bench/NAME."""
    path = os.path.join(bench, name)
    if not os.path.isfile(path):
        return None, "not measured (%s absent)" % rel(path)
    with open(path, encoding="utf-8") as f:
        return json.load(f), "Source: `%s` (written %s)." % (rel(path), written(path))


def missing(area, src, out):
    """A section's result when its bench JSON is absent (`src` says why): the reason after the
    section's heading `out`, and as a gap of `area`."""
    GAPS.append((area, src))
    return out + [src + "\n"], None


def ok(x):
    """A finite number (the benches write NaN, or null, for a figure with no samples, e.g. nothing converged)."""
    return isinstance(x, (int, float)) and x == x and abs(x) != float("inf")


def div(a, b):
    return a / b if ok(a) and ok(b) and b else None


def n(x):
    """A number with 3-4 significant figures."""
    if not ok(x):
        return "–"
    a = abs(x)
    if a >= 100:
        return "%.0f" % x
    if a >= 10:
        return "%.1f" % x
    if a >= 1:
        return "%.2f" % x
    if a >= 0.01:
        return "%.3f" % x
    return "%.1e" % x


def r(x):
    if not ok(x):
        return "–"
    return ("%.0f×" if x >= 100 else "%.1f×" if x >= 10 else "%.2f×") % x


def ni(x):
    return "%d" % x if ok(x) and float(x).is_integer() else n(x)


def spread(d, key, lo=None, hi=None, fmt=n, none=" (median only)"):
    """d[key] as `median (min–max)`: a {median, min, max} object, a list (e.g. one median per repeat: their
    median and range), or a number whose range is d[lo]–d[hi] (default KEY_min, KEY_max). "–" when the median
    is null/NaN; the median and `none` when the file records no range (an older bench layout)."""
    v = d.get(key)
    if isinstance(v, dict):
        m, a, b = v.get("median"), v.get("min"), v.get("max")
    elif isinstance(v, list):
        v = [x for x in v if ok(x)]
        m, a, b = (statistics.median(v), min(v), max(v)) if v else (None, None, None)
    else:
        m, a, b = v, d.get(lo or key + "_min"), d.get(hi or key + "_max")
    if not ok(m):
        return "–"
    return "%s (%s–%s)" % (fmt(m), fmt(a), fmt(b)) if ok(a) and ok(b) else fmt(m) + none


def md_find(bench, name, pattern):
    """A regex match in docs/bench/NAME (the benches' own prose), or None."""
    path = os.path.join(bench, name)
    return re.search(pattern, open(path, encoding="utf-8").read()) if os.path.isfile(path) else None


def table(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(out) + "\n"


def cpu():
    """Model name, logical cores and clock of the machine writing the report."""
    name, mhz = "unknown CPU", None
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                k, _, v = line.partition(":")
                if k.strip() == "model name":
                    name = v.strip()
                elif k.strip() == "cpu MHz" and mhz is None:
                    mhz = float(v)
    except OSError:
        pass
    return name, os.cpu_count(), mhz


def paper_figures(bench):
    """The paper's per-iteration and convergence times and its CPU, from the paper (or solver.md)."""
    texts = [(p, open(p, encoding="utf-8").read()) for p in sorted(glob.glob(os.path.join(ROOT, "..", "shared", "paper", "*.txt")))]
    for path, t in texts:
        it = re.search(r"iteration of the optimization takes about \$(\d+)-(\d+)\$~?msec,\s*leading to convergence in (\d+)-(\d+) seconds", t)
        hw = re.search(r"Intel (Quad-Core i5) ([\d.]+) GHz", t)
        if it and hw:
            return dict(it=(float(it[1]), float(it[2])), conv=(float(it[3]) * 1e3, float(it[4]) * 1e3),
                        cpu=hw[1], ghz=float(hw[2]), src="the paper (`%s`, Robot experiments; Implementation setup)" % os.path.basename(path))
    md = os.path.join(bench, "solver.md")
    if os.path.isfile(md):
        m = re.search(r"paper reports (\d+)–(\d+) ms per iteration and (\d+)–(\d+) s to converge on a ([\d.]+) GHz (i5)", open(md, encoding="utf-8").read())
        if m:
            return dict(it=(float(m[1]), float(m[2])), conv=(float(m[3]) * 1e3, float(m[4]) * 1e3), cpu=m[6], ghz=float(m[5]),
                        src="`%s` (the paper is absent)" % rel(md))
    return None


def guide_results():
    """Test-only figures that docs/GUIDE.md's Results quote (no JSON exists for them)."""
    path = os.path.join(ROOT, "docs", "GUIDE.md")
    t = open(path, encoding="utf-8").read() if os.path.isfile(path) else ""
    t = re.sub(r"\s+", " ", t)
    pin = re.search(r"Pinocchio cross-check .*? at (\d+) random configurations each agree to ≤ ([\d.e+-]+) \(tolerance ([\d.e+-]+)\)", t)
    pupil = re.search(r"(\d+) tags on the pupil reference images in (\d+) image × setting cases, the same tags as pupil-apriltags and every corner within ([\d.e+-]+) px", t)
    return pin, pupil


IT = "iteration ms median (p10–p90)"
CV = "converge ms median (min–max)"


def it_ms(c):
    """Iteration ms: median (p10–p90); median (p90) from a solver.json without p10."""
    if "iteration_ms_p10" in c:
        return spread(c, "iteration_ms_median", "iteration_ms_p10", "iteration_ms_p90")
    return "%s (p90 %s)" % (n(c["iteration_ms_median"]), n(c["iteration_ms_p90"]))


def conv_ms(c, none=" (median only)"):
    """Convergence ms: median (min–max) over the converged samples; "–" when none converged."""
    return spread(c, "convergence_ms_median", "convergence_ms_min", "convergence_ms_max", none=none)


def per_kf(c):
    """Iteration ms per unknown keyframe (keyframe 0 is the measurement and has no unknowns)."""
    return div(c["iteration_ms_median"], c["keyframes"] - 1)


def per_trial(c):
    """Iteration ms per step trial and unknown keyframe."""
    return div(per_kf(c), c.get("trials_per_iteration"))


def vs_paper(paper, key, ours):
    """Paper / ours as "a×–b×" over the paper's range, or "–"."""
    return "%s–%s" % (r(div(paper[key][0], ours)), r(div(paper[key][1], ours))) if paper and ok(ours) else "–"
