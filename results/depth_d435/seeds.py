#!/usr/bin/python3
"""The improved_depth preset over every seed flown on a range (benchmark/RANGE/FAMILY/
improved_depth_seedN/flights.csv, the same 200 starts of the four families for every policy):
each seed against the gap rule (paired), and the preset over its seeds and starts against the gap
and the reactive rule (stats.Comparison: the two-level interval, docs/evaluation.md). Run from
anywhere: /usr/bin/python3 results/depth_d435/seeds.py [selection|test]  (default selection)
"""
import csv
import glob
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, '..', '..', 'scripts'))
import stats  # noqa: E402

FAMILIES = ['rooms', 'corridor', 'hall', 'office']
RANGE = sys.argv[1] if len(sys.argv) > 1 else 'selection'
if RANGE not in ('selection', 'test'):
    sys.exit(f"seeds.py: the range is selection or test, not '{RANGE}'")
SELECTION = os.path.join(HERE, 'benchmark', RANGE)


def flights(policy):
    """{(family, flight): distance} over the four families, and the flights to the 100 m cap."""
    out, capped = {}, 0
    for family in FAMILIES:
        with open(os.path.join(SELECTION, family, policy, 'flights.csv')) as f:
            for r in csv.DictReader(f):
                out[(family, int(r['flight']))] = float(r['safe_flight_distance_m'])
                capped += r['end_reason'] == 'distance cap'
    return out, capped


seeds = sorted({int(os.path.basename(p).rsplit('seed', 1)[1])
                for p in glob.glob(os.path.join(SELECTION, 'rooms', 'improved_depth_seed*'))})
gap, _ = flights('gap')
reactive, _ = flights('reactive')
runs = {}
for s in seeds:
    runs[s], capped = flights(f'improved_depth_seed{s}')
    m, h, n = stats.paired(gap, runs[s])
    mean = stats.mean_ci(list(runs[s].values()))
    print(f"seed {s}: {mean[0]:.2f} ± {mean[1]:.2f} m, {capped}/{n} to the cap; against gap {m:+.2f} ± {h:.2f} m")
for name, reference in (('gap', gap), ('reactive', reactive)):
    c = stats.Comparison([runs[s] for s in seeds], reference)
    m, h, n = c.overall
    ratio, (lo, hi) = c.ratio()
    print(f"{RANGE} range: the preset over seeds {seeds} against the {name} rule: {m:+.2f} ± {h:.2f} m (df {c.df:.1f}), "
          f"{ratio:.2f}x [{lo:.2f}, {hi:.2f}]")
# By family (exploratory: four comparisons, not corrected for their number).
for family in FAMILIES:
    part = lambda d: {k: v for k, v in d.items() if k[0] == family}  # noqa: E731
    c = stats.Comparison([part(runs[s]) for s in seeds], part(gap))
    m, h, n = c.overall
    print(f"{RANGE} range, {family}: the preset against the gap rule {m:+.2f} ± {h:.2f} m (df {c.df:.1f})")
