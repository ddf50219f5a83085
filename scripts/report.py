#!/usr/bin/python3
"""Writes OUT/report.md from the pieces scripts/reproduce.sh leaves in OUT: the training metrics of
every run (bag_eval's *_metrics.csv), the validation flights of every policy (flights.csv), the
plots and the wall times. Means come with 95 % confidence intervals (Student t): across seeds for
trained policies, across flights for the reference policies.

    /usr/bin/python3 scripts/report.py OUT
"""
import csv
import glob
import math
import os
import sys

# Two-sided 95 % quantiles of Student's t for 1..30 degrees of freedom (then the normal's 1.96).
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145,
        2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048,
        2.045, 2.042]


def mean_ci(values):
    """(mean, half-width of the 95 % interval, n); the half-width is None below two values."""
    v = [x for x in values if x is not None and math.isfinite(x)]
    if not v:
        return None, None, 0
    m = sum(v) / len(v)
    if len(v) < 2:
        return m, None, 1
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1))
    t = T975[len(v) - 2] if len(v) - 1 <= len(T975) else 1.96
    return m, t * sd / math.sqrt(len(v)), len(v)


def fmt(stat, digits=3):
    m, h, n = stat
    if m is None:
        return "n/a"
    return f"{m:.{digits}f}" + (f" ± {h:.{digits}f}" if h is not None else "") + f" (n={n})"


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(s):
    try:
        return float(s)
    except (TypeError, ValueError):
        return None


def settings(out):
    s = {}
    with open(os.path.join(out, "settings.txt")) as f:
        for line in f:
            k, _, v = line.strip().partition("=")
            s[k] = v
    return s


def flights_of(path):
    rows = read_rows(path)
    return [num(r["safe_flight_distance_m"]) for r in rows], [num(r["time_per_metre_s"]) for r in rows]


def main(out):
    s = settings(out)
    worlds, algos, seeds = s["worlds"].split(), s["algorithms"].split(), s["seeds"].split()
    lines = ["# Reproduction report", "",
             f"Budget: {int(s['iterations']):,} iterations per training run ({s['agents']} agent(s)); seeds "
             f"{', '.join(seeds)}; {s['flights']} validation flights per policy from the same seeded start poses, "
             f"capped at {s['distance_cap_m']} m.", "",
             "Intervals are 95 % Student-t confidence intervals of the mean: across seeds for trained policies "
             "(each seed one value: its metric, or the mean of its flights), across flights for the reference "
             "policies. n is the number of values behind each mean.", ""]
    for world in worlds:
        lines += [f"## {world}", "", "### Training metrics (Tables 2-3: Eqs. 14-17 over the stable phase)", ""]
        per_algo = {}
        for algo in algos:
            rows = []
            for seed in seeds:
                found = glob.glob(os.path.join(out, "metrics", world, algo, f"seed{seed}_*_metrics.csv"))
                rows += read_rows(found[0]) if found else []
            per_algo[algo] = {k: mean_ci([num(r[k]) for r in rows]) for k in ("r_ave", "d_ave_m", "r_max", "d_max_m")}
        base = algos[0]
        lines += ["| metric | " + " | ".join(algos) + " | " +
                  " | ".join(f"{a} vs {base}" for a in algos[1:]) + " |",
                  "|---" * (2 * len(algos)) + "|"]
        for key, name in (("r_ave", "R_ave"), ("d_ave_m", "D_ave (m)"), ("r_max", "R_max"), ("d_max_m", "D_max (m)")):
            cells = [fmt(per_algo[a][key]) for a in algos]
            b = per_algo[base][key][0]
            pct = []
            for a in algos[1:]:
                v = per_algo[a][key][0]
                pct.append(f"{(v - b) / abs(b) * 100:+.1f} %" if b not in (None, 0) and v is not None else "n/a")
            lines.append(f"| {name} | " + " | ".join(cells + pct) + " |")
        lines += ["", "### Validation flights (Tables 4-5)", "",
                  "| policy | flight distance (m) | processing time per metre (s) |", "|---|---|---|"]
        distance = {}
        for algo in algos:
            d_means, t_means = [], []
            for seed in seeds:
                path = os.path.join(out, "runs", world, algo, f"seed{seed}", "flights", "flights.csv")
                if os.path.exists(path):
                    d, t = flights_of(path)
                    d_means.append(mean_ci(d)[0])
                    t_means.append(mean_ci(t)[0])
            distance[algo] = mean_ci(d_means)
            lines.append(f"| {algo} | {fmt(distance[algo], 2)} | {fmt(mean_ci(t_means), 4)} |")
        for ref in ("random", "reactive"):
            path = os.path.join(out, "reference", world, ref, "flights.csv")
            if os.path.exists(path):
                d, t = flights_of(path)
                distance[ref] = mean_ci(d)
                lines.append(f"| {ref} (reference) | {fmt(distance[ref], 2)} | {fmt(mean_ci(t), 4)} |")
        lines.append("")
        if "reactive" in distance:
            rm, rh, _ = distance["reactive"]
            for algo in algos:
                m, h, _ = distance[algo]
                if m is None:
                    continue
                if m <= rm:
                    verdict = "does **not** beat the reactive reference policy"
                elif h is not None and rh is not None and m - h <= rm + rh:
                    verdict = "flies farther than the reactive reference policy on average, but the intervals overlap"
                else:
                    verdict = "beats the reactive reference policy"
                lines.append(f"- {algo}: {m:.2f} m against the reactive policy's {rm:.2f} m: {verdict}.")
            lines.append("")
        plots = sorted(glob.glob(os.path.join(out, "plots", world, "*.png")))
        if plots:
            lines += ["### Plots (first seed of the first two algorithms)", ""]
            lines += [f"![{os.path.basename(p)}]({os.path.relpath(p, out)})" for p in plots]
            lines.append("")
    timing = os.path.join(out, "timings.csv")
    if os.path.exists(timing):
        totals = {}
        for r in read_rows(timing):
            key = (r["phase"], r["policy"])
            n, ms = totals.get(key, (0, 0))
            totals[key] = (n + 1, ms + int(r["milliseconds"]))
        lines += ["## Wall time", "", "| phase | policy | runs | total (s) | per run (s) |", "|---|---|---|---|---|"]
        for (phase, policy), (n, ms) in sorted(totals.items()):
            lines.append(f"| {phase} | {policy} | {n} | {ms / 1000:.0f} | {ms / 1000 / n:.1f} |")
        lines.append(f"\nAll phases: {sum(ms for _, ms in totals.values()) / 1000 / 60:.1f} min.")
    tmp = os.path.join(out, "report.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, os.path.join(out, "report.md"))


if __name__ == "__main__":
    if len(sys.argv) != 2 or not os.path.exists(os.path.join(sys.argv[1], "settings.txt")):
        sys.exit("usage: report.py OUT  (OUT: a directory written by scripts/reproduce.sh, with settings.txt)")
    main(sys.argv[1])
