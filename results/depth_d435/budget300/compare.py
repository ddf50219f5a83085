#!/usr/bin/python3
"""Seed 3 trained to 300,000 iterations against itself at 150,000 (the same run, continued), the gap
rule and the shipped seed 1, paired over the selection range's 200 flights; run from anywhere:
    /usr/bin/python3 results/depth_d435/budget300/compare.py
"""
import csv, sys, os
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..', 'scripts'))
import stats
HERE = os.path.dirname(os.path.abspath(__file__))
R = os.path.join(HERE, '..', 'benchmark')
N = os.path.join(HERE, 'benchmark')
def load(p):
    with open(p) as f:
        return {int(r['flight']): float(r['safe_flight_distance_m']) for r in csv.DictReader(f)}
def succ(p):
    with open(p) as f:
        rows = list(csv.DictReader(f))
    return sum(r['end_reason'] == 'distance cap' for r in rows), len(rows)
fams = ['rooms', 'corridor', 'hall', 'office']
allA, allB, allG, allS1 = {}, {}, {}, {}
for fam in fams:
    a = load(f'{R}/selection/{fam}/improved_depth_seed3/flights.csv')
    b = load(f'{N}/selection/{fam}/improved_depth_seed3_300k/flights.csv')
    g = load(f'{R}/selection/{fam}/gap/flights.csv')
    s1 = load(f'{R}/selection/{fam}/improved_depth_seed1/flights.csv')
    for k in a: allA[(fam, k)] = a[k]
    for k in b: allB[(fam, k)] = b[k]
    for k in g: allG[(fam, k)] = g[k]
    for k in s1: allS1[(fam, k)] = s1[k]
    m, h, n = stats.paired(a, b)
    mg, hg, _ = stats.paired(g, b)
    print(f"{fam:9s} 150k {stats.mean_ci(list(a.values()))[0]:6.2f}  300k {stats.mean_ci(list(b.values()))[0]:6.2f}  300k-150k {m:+6.2f} ± {h:5.2f}  300k-gap {mg:+6.2f} ± {hg:5.2f}  succ300 {succ(f'{N}/selection/{fam}/improved_depth_seed3_300k/flights.csv')}")
for name, a in (('150k', allA), ('gap', allG), ('seed1 (shipped)', allS1)):
    m, h, n = stats.paired(a, allB)
    print(f"overall 300k - {name}: {m:+.2f} ± {h:.2f} m (n={n}); 300k mean {stats.mean_ci(list(allB.values()))[0]:.2f}, {name} mean {stats.mean_ci(list(a.values()))[0]:.2f}")
for w in ['long_corridor', 'compact_living_room']:
    a = load(f'{R}/worlds/{w}/improved_depth_seed3/flights.csv'); b = load(f'{N}/worlds/{w}/improved_depth_seed3_300k/flights.csv')
    m, h, n = stats.paired(a, b)
    print(f"{w}: 150k {stats.mean_ci(list(a.values()))[0]:.2f} 300k {stats.mean_ci(list(b.values()))[0]:.2f} diff {m:+.2f} ± {h:.2f}")
