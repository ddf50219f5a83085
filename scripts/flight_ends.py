#!/usr/bin/python3
"""How validation flights end, from flight_steps' steps.csv: a Markdown summary per policy.

  scripts/flight_ends.py NAME=STEPS.csv [NAME=STEPS.csv ...] [--high-m 2.2] [--seen 0.15] [--spots 4]

For each policy: the end reasons; the altitude it flies at (mean z over every observation, and the
share of observations above --high-m); and for the flights that end early (a crash: the reward's
depth window under its threshold, or a collision: the body's sweep hit something), the height of
the end and what the camera's central window saw at the last observation: depth_score below --seen
means the obstacle was ahead in view, at or above it means the window saw free space (the drone hit
something beside, above or below it: a lintel, a corner, furniture under the view). The spots are
the places (0.5 m cells, x and y in the world frame) where most flights end, with their mean height:
look them up in the world's file (config/worlds) or its top view (world_tool topview) to say what
is there. rosrun uav_dqn flight_steps EVAL_DIR writes steps.csv (docs/evaluation.md).
"""
import argparse
import collections
import csv
import statistics
import sys


def flights_of(path):
    flights = collections.OrderedDict()
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            flights.setdefault(int(row["flight"]), []).append(row)
    if not flights:
        raise ValueError(f"{path}: no steps")
    return flights


def summary(name, flights, high_m, seen, spots):
    steps = [s for f in flights.values() for s in f]
    z = [float(s["z_m"]) for s in steps]
    ends = collections.Counter(f[-1]["end_reason"] or "(none)" for f in flights.values())
    early = [f for f in flights.values() if f[-1]["end_reason"] in ("crash", "collision")]
    lines = [f"### {name}", ""]
    lines.append(f"- {len(flights)} flights: " + ", ".join(f"{n} {r}" for r, n in ends.most_common()))
    lines.append(f"- altitude: mean {statistics.mean(z):.2f} m over {len(z)} observations, "
                 f"{100.0 * sum(v > high_m for v in z) / len(z):.1f} % above {high_m:g} m")
    if early:
        last = [f[-1] for f in early]
        in_view = sum(float(s["depth_score"]) < seen for s in last)
        hz = [float(s["z_m"]) for s in last]
        lines.append(f"- {len(early)} early ends: {in_view} with the obstacle ahead in view (depth_score < {seen:g}), "
                     f"{len(early) - in_view} with the central window seeing free space; end height median "
                     f"{statistics.median(hz):.2f} m, {sum(v > high_m for v in hz)} above {high_m:g} m")
        cells = collections.defaultdict(list)
        for s in last:
            cells[(round(float(s["x_m"]) * 2) / 2, round(float(s["y_m"]) * 2) / 2)].append(s)
        lines += ["", "| where (x, y) | flights | mean height | crash / collision | mean depth_score |", "|---|---|---|---|---|"]
        for (x, y), group in sorted(cells.items(), key=lambda kv: -len(kv[1]))[:spots]:
            crashes = sum(s["end_reason"] == "crash" for s in group)
            lines.append(f"| ({x:.1f}, {y:.1f}) | {len(group)} | {statistics.mean(float(s['z_m']) for s in group):.2f} m | "
                         f"{crashes} / {len(group) - crashes} | {statistics.mean(float(s['depth_score']) for s in group):.3f} |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("policies", nargs="+", metavar="NAME=STEPS.csv")
    ap.add_argument("--high-m", type=float, default=2.2, help="altitude counted as high (m)")
    ap.add_argument("--seen", type=float, default=0.15, help="depth_score under which the obstacle was in view")
    ap.add_argument("--spots", type=int, default=4, help="how many end places to list")
    a = ap.parse_args()
    out = []
    for spec in a.policies:
        name, sep, path = spec.partition("=")
        if not sep or not name or not path:
            sys.exit(f"flight_ends.py: '{spec}' is not NAME=STEPS.csv")
        try:
            out.append(summary(name, flights_of(path), a.high_m, a.seen, a.spots))
        except (OSError, ValueError, KeyError) as e:
            sys.exit(f"flight_ends.py: {path}: {e}")
    print("\n".join(out), end="")


if __name__ == "__main__":
    main()
