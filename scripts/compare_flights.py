#!/usr/bin/python3
"""Two sets of flights over the same starts, compared flight by flight (scripts/stats.py): each
set's mean distance with its 95 % interval and its successes, B - A paired with its interval, the
ratio of the means and the verdict from the paired interval.

    compare_flights.py A/flights.csv B/flights.csv [--labels A,B]

e.g. the lock-step validation of a policy (evaluate.launch) against its closed-loop flights
(closed_loop.launch) from the same seed: flight i of both starts at the same pose.
"""
import argparse
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stats import Comparison, mean_ci, verdict  # noqa: E402


def read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return ({int(r["flight"]): float(r["safe_flight_distance_m"]) for r in rows},
            sum(r["end_reason"] == "distance cap" for r in rows), len(rows))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--labels", default="A,B")
    args = ap.parse_args()
    labels = args.labels.split(",")
    if len(labels) != 2:
        sys.exit("compare_flights.py: --labels takes two names, A,B")
    try:
        (a, a_ok, a_n), (b, b_ok, b_n) = read(args.a), read(args.b)
    except (OSError, KeyError, ValueError) as e:
        sys.exit(f"compare_flights.py: cannot read the flights: {e}")
    for name, d, ok, n in ((labels[0], a, a_ok, a_n), (labels[1], b, b_ok, b_n)):
        m, h, _ = mean_ci(list(d.values()))
        print(f"{name}: {m:.2f} ± {h:.2f} m over {n} flights, {ok}/{n} successes")
    c = Comparison([b], a)
    m, h, n = c.overall
    r, (lo, hi) = c.ratio()
    print(f"{labels[1]} - {labels[0]}, paired over {n} flights: {m:+.2f} ± {h:.2f} m, {r:.2f}x [{lo:.2f}, {hi:.2f}]: "
          f"{verdict(c.overall, c.flights)}")


if __name__ == "__main__":
    main()
