#!/usr/bin/python3
"""The hole-fill ablation (improved_depth_fill, seed 1) against the same seed of the preset (the
shipped policy), the preset's four seeds and the gap rule, paired over the selection range's
flights with the depth camera model; and, where its true-depth flights exist, what the camera
model costs each. Run from anywhere:
    /usr/bin/python3 results/depth_d435/fill/compare.py
"""
import csv, os, sys
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, '..', '..', '..', 'scripts'))
import stats
BASE = os.path.join(HERE, '..', 'benchmark')                  # the preset's flights, sensor depth
NEW = os.path.join(HERE, 'benchmark')                         # this ablation's, sensor depth
BASE_CLEAN = os.path.join(HERE, '..', 'clean_depth', 'benchmark')
NEW_CLEAN = os.path.join(HERE, 'clean_depth', 'benchmark')
FILL = 'improved_depth_fill_seed1'
FAMILIES = ['rooms', 'corridor', 'hall', 'office']


def flights(root, where, policy):
    path = os.path.join(root, where, policy, 'flights.csv')
    if not os.path.isfile(path):
        return None
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return ({int(r['flight']): float(r['safe_flight_distance_m']) for r in rows},
            sum(r['end_reason'] == 'distance cap' for r in rows))


def pooled(root, policy, worlds):
    out, caps = {}, 0
    for w in worlds:
        got = flights(root, w, policy)
        if got is None:
            return None
        out.update({(w, k): v for k, v in got[0].items()})
        caps += got[1]
    return out, caps


def mean(d):
    return sum(d.values()) / len(d)


def line(name, a, b):  # b - a, paired
    m, h, n = stats.paired(a, b)
    return f"{name}: {m:+.2f} ± {h:.2f} m (n={n})"


sel = [f'selection/{f}' for f in FAMILIES]
fill, fill_caps = pooled(NEW, FILL, sel)
print(f"overall (selection, 200 flights): fill {mean(fill):.2f} m, {fill_caps}/200 to the cap")
for policy in ['improved_depth_seed1', 'improved_depth_seed0', 'improved_depth_seed2', 'improved_depth_seed3', 'gap']:
    base, caps = pooled(BASE, policy, sel)
    print(f"  {line('fill - ' + policy, base, fill)}; {policy} {mean(base):.2f} m, {caps}/200")
for f in FAMILIES + ['long_corridor', 'compact_living_room']:
    where = f'selection/{f}' if f in FAMILIES else f'worlds/{f}'
    a, b, g = flights(BASE, where, 'improved_depth_seed1'), flights(NEW, where, FILL), flights(BASE, where, 'gap')
    print(f"{f:20s} seed1 {mean(a[0]):6.2f}  fill {mean(b[0]):6.2f} ({b[1]}/50)  {line('fill - seed1', a[0], b[0])};"
          f"  {line('fill - gap', g[0], b[0])}")
clean = pooled(NEW_CLEAN, FILL, sel)
if clean:
    base_clean, _ = pooled(BASE_CLEAN, 'improved_depth_seed1', sel)
    base, _ = pooled(BASE, 'improved_depth_seed1', sel)
    for name, sensor, true in (('fill', fill, clean[0]), ('seed1', base, base_clean)):
        m, h, n = stats.paired(sensor, true)
        print(f"camera model's cost, {name}: true {mean(true):.2f} - sensor {mean(sensor):.2f} = {m:+.2f} ± {h:.2f} m "
              f"(true / sensor {mean(true) / mean(sensor):.3f})")
