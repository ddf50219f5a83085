#!/usr/bin/python3
"""The benchmark's report (scripts/experiment.py benchmark): OUT/benchmark_RANGE.md from the flights of
OUT/RANGE/FAMILY/POLICY and OUT/worlds/WORLD/POLICY.

Per world and overall (the generated families pooled, a flight keyed by (family, index)): each
policy's mean flight with its 95 % interval, its successes and what the starts allow, and its
paired difference to the reactive and to the gap rule on the same starts, with the verdict read
from the interval only (scripts/stats.py, as report.py); then every two trained policies against
each other, paired the same way, overall and in each of the paper's worlds. The last line is
`benchmark: POLICY RATIO x the reactive rule overall [LO, HI], ...` for the scripts that call it.

    benchmark_report.py --suite config/benchmark/suite.yaml --range selection --out DIR [--camera PRESET]

The claims decided in advance are the pooled verdicts (the Overall table: each trained policy
against the reactive and the gap rule); the per-world tables and the policies against each other
are exploratory (many comparisons, not corrected for their number).
"""
import argparse
import csv
import datetime
import os
import subprocess
import sys

import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stats import Comparison, mean_ci, verdict  # noqa: E402

REFERENCES = ("random", "reactive", "gap")


def read_flights(path):
    """{flight index: (distance, success, reach_m or None)} of a flights.csv."""
    out = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            reach = r.get("reach_m") or ""
            out[int(r["flight"])] = (float(r["safe_flight_distance_m"]), r["end_reason"] == "distance cap",
                                     float(reach) if reach else None)
    return out


def distances(flights):
    """{key: distance} of {key: (distance, success, reach)}."""
    return {k: v[0] for k, v in flights.items()}


def fmt(stat, digits=2):
    m, h, _ = stat
    if m is None:
        return "-"
    return f"{m:.{digits}f}" + (f" ± {h:.{digits}f}" if h is not None else "")


def ratio_text(c):
    r, (lo, hi) = c.ratio()
    if r is None:
        return "-"
    return f"{r:.2f}x" + (f" [{lo:.2f}, {hi:.2f}]" if lo is not None else "")


def table(lines, flights, cap, min_flights):
    """One world's (or the pooled) table: flights is {policy: {key: (distance, success, reach)}}."""
    dist = {p: distances(f) for p, f in flights.items()}
    allowed = [min(cap, v[2]) if v[2] else cap for f in flights.values() for v in f.values()]
    lines += ["| policy | flights | flight distance (m) | successes | against reactive (paired, m) | "
              "x reactive | verdict | against gap (paired, m) | verdict |",
              "|---|---|---|---|---|---|---|---|---|"]
    for p, f in flights.items():
        row = [p, str(len(f)), fmt(mean_ci(list(dist[p].values()))), f"{sum(v[1] for v in f.values())}/{len(f)}"]
        for ref in ("reactive", "gap"):
            if ref not in dist or p == ref:
                row += ["-", "-", "-"] if ref == "reactive" else ["-", "-"]
                continue
            c = Comparison([dist[p]], dist[ref])
            row += [fmt(c.overall)] + ([ratio_text(c)] if ref == "reactive" else []) + [verdict(c.overall, c.flights, min_flights)]
        lines.append("| " + " | ".join(row) + " |")
    if allowed:
        n = len(flights) or 1
        lines.append(f"\nThe starts allow {sum(allowed) / len(allowed):.2f} m on average (min({cap:g} m, the world's "
                     f"reach from each start); {len(allowed) // n} starts per policy).")


def pairs_table(lines, columns, min_flights):
    """Every two trained policies paired on the same starts (the first minus the second), one column
    per world: columns is [(title, {policy: {key: (distance, success, reach)}})]."""
    trained = sorted({p for _, flights in columns for p in flights if p not in REFERENCES})
    if len(trained) < 2:
        return
    lines += ["", "## Between the trained policies (paired on the same starts: the first minus the second): exploratory", "",
              "| policy | against | " + " | ".join(f"{t} (paired, m) | verdict" for t, _ in columns) + " |",
              "|---|---|" + "---|---|" * len(columns)]
    for i, a in enumerate(trained):
        for b in trained[i + 1:]:
            row = [a, b]
            for _, flights in columns:
                if a in flights and b in flights:
                    c = Comparison([distances(flights[a])], distances(flights[b]))
                    row += [fmt(c.overall), verdict(c.overall, c.flights, min_flights)]
                else:
                    row += ["-", "-"]
            lines.append("| " + " | ".join(row) + " |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--suite", required=True)
    ap.add_argument("--range", required=True, choices=("selection", "test"))
    ap.add_argument("--out", required=True)
    ap.add_argument("--camera", default=None, help="the camera the flights flew with (experiment.py benchmark --camera); default: the suite's")
    ap.add_argument("--clean-depth", action="store_true", help="the flights saw the camera's true depth (experiment.py benchmark --clean-depth)")
    ap.add_argument("--actions", default="pedra", help="the reference rules' action grid (experiment.py benchmark --actions)")
    a = ap.parse_args()
    suite = yaml.safe_load(open(a.suite))
    n, cap = suite["flights"], suite["distance_cap_m"]
    worlds = [(f, os.path.join(a.out, a.range, f)) for f in suite["families"]] + \
             [(w, os.path.join(a.out, "worlds", w)) for w in suite["worlds"]]
    found = {}  # world: {policy: flights}
    for world, d in worlds:
        if not os.path.isdir(d):
            continue
        for p in sorted(os.listdir(d), key=lambda p: (p not in REFERENCES, REFERENCES.index(p) if p in REFERENCES else 0, p)):
            path = os.path.join(d, p, "flights.csv")
            if os.path.isfile(path):
                found.setdefault(world, {})[p] = read_flights(path)
    try:
        commit = subprocess.run(["git", "-C", os.path.dirname(os.path.abspath(__file__)), "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True).stdout.strip()
    except OSError:
        commit = "?"
    lines = [f"# Benchmark {suite['name']}: the {a.range} range", "",
             f"Generated worlds {suite['ranges'][a.range]} of each family (flight i of a family flies its world "
             f"FIRST + i), never drawn by a training over the families ({suite['training_range']}), and the paper's "
             f"worlds; {n} flights each, the same starts for every policy (seed {suite['seed']}), up to {cap:g} m; "
             f"camera {a.camera or suite['camera']}{' with its true depth (the depth camera model off)' if a.clean_depth else ''}, appearance {suite['appearance']}; "
             f"the rules fly the action grid {a.actions}, each policy the one it was trained with. Intervals are 95 % (scipy.stats); "
             f"a verdict comes from the paired interval only and needs {n} flights. The claims are the Overall table's "
             f"verdicts; the per-world tables and the policies against each other are *exploratory* (many comparisons, "
             f"not corrected for their number). Written {datetime.date.today()} at commit {commit}.", ""]
    protocol = os.path.join(a.out, "test_protocol.md")  # scripts/selection.py mark: the choice this range tests
    if a.range == "test" and os.path.isfile(protocol):
        lines += open(protocol).read().splitlines() + [""]
    pooled = {}
    for world, _ in worlds:
        if world in suite["families"]:
            for p, f in found.get(world, {}).items():
                if len(f) == n:  # only complete flight sets are pooled
                    pooled.setdefault(p, {}).update({(world, k): v for k, v in f.items()})
    families = [f for f in suite["families"] if f in found]
    pooled = {p: f for p, f in pooled.items() if len(f) == n * len(families)}
    lines += [f"## Overall: the {len(families)} generated families pooled ({n * len(families)} flights per policy)", ""]
    table(lines, pooled, cap, n)
    for world, _ in worlds:
        if world in found:
            lines += ["", f"## {world}" + (" (generated)" if world in suite["families"] else " (the paper's world)")
                      + ": exploratory", ""]
            table(lines, found[world], cap, n)
    pairs_table(lines, [("overall", pooled)] + [(w, found[w]) for w in suite["worlds"] if w in found], n)
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, f"benchmark_{a.range}.md")
    with open(path + ".tmp", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(path + ".tmp", path)
    summary = []
    for p, f in pooled.items():
        if p in REFERENCES or "reactive" not in pooled:
            continue
        c = Comparison([distances(f)], distances(pooled["reactive"]))
        summary.append(f"{p} {ratio_text(c)} the reactive rule overall")
    print(f"benchmark: {'; '.join(summary) if summary else 'no trained policy flown'}; report in {path}")


if __name__ == "__main__":
    main()
