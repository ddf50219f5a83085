#!/usr/bin/python3
"""Two sets of flights over the same starts, compared flight by flight (scripts/stats.py): each
set's mean distance with its 95 % interval and its successes, B - A paired with its interval, the
ratio of the means and the verdict from the paired interval.

    compare_flights.py A/flights.csv B/flights.csv [--labels A,B]
    compare_flights.py RANGE_A:POLICY_A RANGE_B:POLICY_B [--labels A,B]

A set is one flights.csv, or RANGE:POLICY, a benchmark range's folder (e.g. OUT/benchmark/selection,
one subfolder per world or family) and a policy's name in it: RANGE/*/POLICY/flights.csv pooled,
flight i of world W paired with flight i of W in the other set, over the worlds both flew; a line
per world follows the pooled one. E.g. an ablation's seed against the preset's same seed on the
selection range:

    compare_flights.py results/depth_d435/benchmark/selection:improved_depth_seed1 \\
        results/depth_d435/dqfd/benchmark/selection:improved_depth_dqfd_seed1

or the lock-step validation of a policy (evaluate.launch) against its closed-loop flights
(closed_loop.launch) from the same seed: flight i of both starts at the same pose.
"""
import argparse
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stats import Comparison, mean_ci, verdict  # noqa: E402


def read(path):
    """({flight: distance}, successes, flights) of one flights.csv."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return ({int(r["flight"]): float(r["safe_flight_distance_m"]) for r in rows},
            sum(r["end_reason"] == "distance cap" for r in rows), len(rows))


def read_range(spec):
    """{world: read()} of RANGE:POLICY, the worlds of RANGE where POLICY flew."""
    folder, sep, policy = spec.rpartition(":")
    if not sep or not policy or not os.path.isdir(folder):
        raise ValueError(f"{spec!r} is not RANGE:POLICY with RANGE a folder")
    worlds = {w: read(os.path.join(folder, w, policy, "flights.csv")) for w in sorted(os.listdir(folder))
              if os.path.isfile(os.path.join(folder, w, policy, "flights.csv"))}
    if not worlds:
        raise ValueError(f"no {policy}/flights.csv in any world of {folder}")
    return worlds


def pooled(sets, worlds):
    """One {(world, flight): distance}, the successes and the flights of `sets` over `worlds`."""
    d = {(w, k): v for w in worlds for k, v in sets[w][0].items()}
    return d, sum(sets[w][1] for w in worlds), sum(sets[w][2] for w in worlds)


def report(labels, a, a_ok, a_n, b, b_ok, b_n, indent=""):
    for name, d, ok, n in ((labels[0], a, a_ok, a_n), (labels[1], b, b_ok, b_n)):
        m, h, _ = mean_ci(list(d.values()))
        print(f"{indent}{name}: {m:.2f} ± {h:.2f} m over {n} flights, {ok}/{n} successes")
    c = Comparison([b], a)
    m, h, n = c.overall
    if m is None or h is None:
        print(f"{indent}{labels[1]} - {labels[0]}: {n} paired flights, no interval")
        return
    r, (lo, hi) = c.ratio()
    print(f"{indent}{labels[1]} - {labels[0]}, paired over {n} flights: {m:+.2f} ± {h:.2f} m, {r:.2f}x "
          f"[{lo:.2f}, {hi:.2f}]: {verdict(c.overall, c.flights)}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--labels", default="A,B")
    args = ap.parse_args()
    labels = args.labels.split(",")
    if len(labels) != 2:
        sys.exit("compare_flights.py: --labels takes two names, A,B")
    files = [x.endswith(".csv") for x in (args.a, args.b)]
    if any(files) and not all(files):
        sys.exit("compare_flights.py: a flights.csv compares with a flights.csv, RANGE:POLICY with RANGE:POLICY")
    try:
        if all(files):
            report(labels, *read(args.a), *read(args.b))
            return
        sa, sb = read_range(args.a), read_range(args.b)
    except (OSError, KeyError, ValueError) as e:
        sys.exit(f"compare_flights.py: cannot read the flights: {e}")
    worlds = [w for w in sa if w in sb]
    if not worlds:
        sys.exit(f"compare_flights.py: the two sets share no world ({', '.join(sa)} against {', '.join(sb)})")
    missing = sorted(set(sa) ^ set(sb))
    print(f"over the worlds both flew: {', '.join(worlds)}" + (f" (left out: {', '.join(missing)})" if missing else ""))
    report(labels, *pooled(sa, worlds), *pooled(sb, worlds))
    if len(worlds) > 1:
        for w in worlds:
            print(f"{w}:")
            report(labels, *sa[w], *sb[w], indent="  ")


if __name__ == "__main__":
    main()
