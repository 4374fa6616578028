#!/usr/bin/env python3
"""The HQP solver beside DAQP's hierarchical mode, on the same problems, in one run.

Writes seeded problem families and the controller's captured stacks as the JSON of
`sotc hqp solve` into a temporary directory, runs the solver's half
(`cargo bench -p sot-hqp --bench peer -- DIR`), solves every problem with DAQP (PyPI `daqp`),
and prints, per family, the median times, their ratio, the iterations, and which optimum is
lexicographically lower.

DAQP's time is its own: the `setup_time + solve_time` that its C library measures around its
work and returns in `info` (the Python call's overhead is not in it; the script also prints the
wall time of an empty call for reference). Ours is measured by the bench around `Solver::solve`.
Both are medians over REPEAT solves of each problem, then the median over the family's problems.

    python3 runtime/hqp/benches/peer/daqp_peer.py [--repeat 201] [--families NAME,...]
        [--primal-tol 1e-6] [--json FILE]

DAQP runs with its default settings; `--primal-tol` sets its primal feasibility tolerance (its
default is 1e-6; at 1e-9 its levels come out as far above the lexicographic optimum as with the
default, on every family).
The controller's stacks are `runtime/hqp/tests/hqp_support/controller_stack.json` (the
controller benchmark's double support) and `stacks/*.json` (examples/yoga.sot in double support,
in a transition and in single support, written by
`SOT_HQP_STACKS=DIR cargo bench -p sot-tests --bench yoga_cycle`).

Requirements: numpy and daqp (`pip install -r runtime/hqp/benches/peer/requirements.txt`).
"""

import argparse
import json
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

try:
    import daqp
except ImportError:
    sys.exit("error: DAQP is not installed\nhelp: pip install -r runtime/hqp/benches/peer/requirements.txt")

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[3]
# DAQP's infinity for an absent bound.
DAQP_INF = 1e30
# Two optima differ at a level when their slack norms differ by more than this (relative).
LEVEL_TOLERANCE = 1e-6
# Problems per family.
PER_FAMILY = 8

# name: (variables, equality rows on top, two-sided inequalities on top, share of them
#        violated at the lower levels' goal, lower levels' rows, kind)
FAMILIES = {
    "n30_no_ineq":        (30, 6, 0, 0.0, [4, 6, 8, 10, 30], "plain"),
    "n50_50ineq_20pc":    (50, 12, 50, 0.2, [6, 8, 12, 12, 50], "plain"),
    "n74_128ineq_50pc":   (74, 18, 128, 0.5, [6, 9, 12, 15, 74], "plain"),
    "n74_128ineq_20pc":   (74, 18, 128, 0.2, [6, 9, 12, 15, 74], "plain"),
    "n100_150ineq_30pc":  (100, 24, 150, 0.3, [8, 12, 16, 20, 100], "plain"),
    "n50_rank_deficient": (50, 12, 50, 0.3, [10, 12, 16, 16, 50], "rank_deficient"),
    "n50_infeasible":     (50, 12, 50, 0.3, [8, 10, 12, 12, 50], "infeasible"),
    "n40_ineq_every_level": (40, 10, 40, 0.3, [6, 8, 10, 12, 40], "ineq_every_level"),
}


def level(a=None, b=None, c=None, lower=None, upper=None, name=""):
    bound = lambda v: [None if not np.isfinite(x) else float(x) for x in v]
    have_a = a is not None and len(a)
    have_c = c is not None and len(c)
    return {
        "name": name,
        "equalities": {"A": a.tolist() if have_a else [], "b": b.tolist() if have_a else []},
        "inequalities": {"C": c.tolist() if have_c else [],
                         "lower": bound(lower) if have_c else [],
                         "upper": bound(upper) if have_c else []},
    }


def two_sided(rng, c_rows, goal, share):
    """Bounds that hold x = 0 and exclude `goal` on about `share` of the rows."""
    c = c_rows @ goal
    lower = np.empty(len(c))
    upper = np.empty(len(c))
    for i, ci in enumerate(c):
        width = 0.5 + rng.random()
        if rng.random() < share:
            cut = ci * rng.uniform(0.1, 0.7)
            if ci > 0:
                lower[i], upper[i] = -width, cut
            else:
                lower[i], upper[i] = cut, width
        else:
            lower[i], upper[i] = min(0.0, ci) - width, max(0.0, ci) + width
    return lower, upper


def family_problem(name, seed):
    n, top_eq, top_ineq, share, lower_rows, kind = FAMILIES[name]
    rng = np.random.default_rng([seed, sum(map(ord, name))])
    goal = 2.0 * rng.standard_normal(n)
    levels = []
    a0 = rng.standard_normal((top_eq, n)) / np.sqrt(n)
    c0 = rng.standard_normal((top_ineq, n)) / np.sqrt(n)
    lo, up = two_sided(rng, c0, goal, share)
    levels.append(level(a0, np.zeros(top_eq), c0, lo, up, "top"))
    previous = []
    for k, rows in enumerate(lower_rows):
        if kind == "rank_deficient" and k < len(lower_rows) - 1:
            rank = max(1, rows // 2)
            a = rng.standard_normal((rows, rank)) @ rng.standard_normal((rank, n)) / n
        else:
            a = rng.standard_normal((rows, n)) / np.sqrt(n)
        b = a @ goal + 0.1 * rng.standard_normal(rows)
        if kind == "infeasible" and k == 3 and previous:
            # Rows of a level above asked again with other targets.
            a_above, b_above = previous[1]
            a = np.vstack([a, a_above[:4]])
            b = np.concatenate([b, b_above[:4] + 1.0])
        c = lo_k = up_k = None
        if kind == "ineq_every_level" and k < len(lower_rows) - 1:
            c = rng.standard_normal((rows, n)) / np.sqrt(n)
            lo_k, up_k = two_sided(rng, c, goal, share)
        previous.append((a, b))
        levels.append(level(a, b, c, lo_k, up_k, f"task{k}"))
    return {"n": n, "levels": levels}


def daqp_arrays(problem):
    """DAQP's hierarchical form: the levels' rows stacked, break points at each level's end.

    Every row has sense 0: DAQP's hierarchical mode softens the rows of each level below the
    first itself, and keeps the first level hard (sense 8 there would soften it too, and DAQP
    then trades its violations against the levels below). An equality is a row with equal
    bounds."""
    rows, lows, ups, breaks = [], [], [], []
    for lev in problem["levels"]:
        eq = lev.get("equalities")
        if eq:
            for r, t in zip(eq["A"], eq["b"]):
                rows.append(r); lows.append(t); ups.append(t)
        ineq = lev.get("inequalities")
        if ineq:
            for r, lo, up in zip(ineq["C"], ineq["lower"], ineq["upper"]):
                rows.append(r)
                lows.append(-DAQP_INF if lo is None else lo)
                ups.append(DAQP_INF if up is None else up)
        breaks.append(len(rows))
    return (np.array(rows, dtype=float), np.array(ups, dtype=float),
            np.array(lows, dtype=float), np.zeros(len(rows), dtype=np.int32),
            np.array(breaks, dtype=np.int32))


def slacks(problem, x):
    """Per-level slack norm at `x`: equality residuals and inequality violations."""
    out = []
    for lev in problem["levels"]:
        w = []
        eq = lev.get("equalities")
        if eq and eq["A"]:
            w.extend(np.array(eq["A"]) @ x - np.array(eq["b"]))
        ineq = lev.get("inequalities")
        if ineq and ineq["C"]:
            v = np.array(ineq["C"]) @ x
            lo = np.array([-np.inf if b is None else b for b in ineq["lower"]])
            up = np.array([np.inf if b is None else b for b in ineq["upper"]])
            w.extend(np.maximum(0.0, lo - v) + np.maximum(0.0, v - up))
        out.append(float(np.linalg.norm(w)) if w else 0.0)
    return out


def compare(ours, theirs):
    """The first level whose slack differs: (level, DAQP's slack minus ours, relative to
    `1 + ours`), or None. Positive: DAQP's optimum is lexicographically above ours."""
    for k, (a, b) in enumerate(zip(ours, theirs)):
        if abs(a - b) > LEVEL_TOLERANCE * (1.0 + max(a, b)):
            return k, (b - a) / (1.0 + a)
    return None


def time_daqp(problem, repeat, primal_tol):
    a, up, lo, sense, breaks = daqp_arrays(problem)
    times, result = [], None
    for _ in range(repeat):
        result = daqp.solve(None, None, a, up.copy(), lo.copy(), sense.copy(), breaks,
                            primal_tol=primal_tol)
        info = result[3]
        times.append((info["setup_time"] + info["solve_time"]) * 1e6)
    x, _, exitflag, info = result
    return statistics.median(times), np.array(x), exitflag, info["iterations"]


def empty_call_us(repeat):
    a = np.eye(2); up = np.ones(2); lo = -np.ones(2)
    sense = np.zeros(2, dtype=np.int32); breaks = np.array([1, 2], dtype=np.int32)
    wall = []
    for _ in range(repeat):
        t = time.perf_counter()
        daqp.solve(None, None, a, up, lo, sense, breaks)
        wall.append((time.perf_counter() - t) * 1e6)
    return statistics.median(wall)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=201)
    parser.add_argument("--families", default=",".join(FAMILIES) + ",controller")
    parser.add_argument("--json", type=pathlib.Path, help="also write the rows here")
    parser.add_argument("--primal-tol", type=float, default=1e-6,
                        help="DAQP's primal feasibility tolerance (its default: 1e-6)")
    args = parser.parse_args()
    chosen = args.families.split(",")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        problems = {}
        for name in chosen:
            if name == "controller":
                for path in sorted((HERE / "stacks").glob("*.json")) + [
                        ROOT / "runtime/hqp/tests/hqp_support/controller_stack.json"]:
                    problems[f"controller__{path.stem}"] = json.loads(path.read_text())
            elif name in FAMILIES:
                for seed in range(PER_FAMILY):
                    problems[f"{name}__{seed}"] = family_problem(name, seed)
            else:
                sys.exit(f"error: unknown family `{name}`\nhelp: one of {', '.join(FAMILIES)}, controller")
        for key, problem in problems.items():
            (tmp / f"{key}.json").write_text(json.dumps(problem))
        run = subprocess.run(
            ["cargo", "bench", "-q", "-p", "sot-hqp", "--bench", "peer", "--", str(tmp), str(args.repeat)],
            cwd=ROOT, capture_output=True, text=True)
        if run.returncode != 0:
            sys.exit(f"error: the solver's bench failed\n{run.stderr}")
        ours = {pathlib.Path(r["file"]).stem: r for r in map(json.loads, run.stdout.splitlines())}
        rows = []
        for key, problem in problems.items():
            o = ours[key]
            d_us, d_x, flag, d_iter = time_daqp(problem, args.repeat, args.primal_tol)
            our_slack = slacks(problem, np.array(o["x"]))
            their_slack = slacks(problem, d_x)
            rows.append({
                "problem": key, "family": key.split("__")[0], "n": problem["n"],
                "ours_cold_us": o["cold_us"], "ours_warm_us": o["warm_us"], "daqp_us": d_us,
                "ours_iterations": o["iterations"], "daqp_iterations": d_iter,
                "ours_status": o["status"], "daqp_exitflag": flag, "active": o["active"],
                "first_difference": compare(our_slack, their_slack),
                "ours_slack": our_slack, "daqp_slack": their_slack,
            })
    print(f"DAQP (primal_tol {args.primal_tol:g}): an empty hierarchical call from Python takes "
          f"{empty_call_us(args.repeat):.1f} us wall (not in DAQP's times)")
    print()
    print("| family | problems | ours cold µs | ours warm µs | DAQP µs | cold / DAQP | warm / DAQP "
          "| iterations ours / DAQP | active | DAQP above ours (levels, max excess) | ours above DAQP |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    families = list(dict.fromkeys(r["family"] for r in rows))
    for fam in families:
        rs = [r for r in rows if r["family"] == fam]
        med = lambda k: statistics.median(r[k] for r in rs)
        cold_ratio = statistics.median(r["ours_cold_us"] / r["daqp_us"] for r in rs)
        worst = max(r["ours_cold_us"] / r["daqp_us"] for r in rs)
        warm_ratio = statistics.median(r["ours_warm_us"] / r["daqp_us"] for r in rs)
        above = [r["first_difference"] for r in rs if r["first_difference"] and r["first_difference"][1] > 0]
        below = [r["first_difference"] for r in rs if r["first_difference"] and r["first_difference"][1] < 0]
        excess = f"{len(above)}, {100 * max(e for _, e in above):.2g} %" if above else "0"
        print(f"| {fam} | {len(rs)} | {med('ours_cold_us'):.1f} | {med('ours_warm_us'):.1f} "
              f"| {med('daqp_us'):.1f} | {cold_ratio:.2f} (worst {worst:.2f}) | {warm_ratio:.2f} "
              f"| {med('ours_iterations'):.0f} / {med('daqp_iterations'):.0f} | {med('active'):.0f} "
              f"| {excess} | {len(below)} |")
        bad = [r["problem"] for r in rs if r["ours_status"] != "optimal"]
        if bad:
            print(f"|   not optimal (ours): {', '.join(bad)} |")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
