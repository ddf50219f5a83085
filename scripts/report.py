#!/usr/bin/python3
"""Writes OUT/report.md from the pieces scripts/experiment.py reproduce leaves in OUT: the training metrics of
every run (bag_eval's *_metrics.csv), the validation flights of every policy (flights.csv), the
plots and the wall times, for whatever worlds, algorithms and seeds OUT holds. Means come with 95 %
confidence intervals (Student t): across seeds for trained policies (across the flights of the one
seed when there is one), across flights for the reference policies; verdicts only from paired
differences on the same starts and their intervals (scripts/stats.py).

    /usr/bin/python3 scripts/report.py OUT
"""
import csv
import glob
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stats import Comparison, across_seeds, mean_ci, mean_over_seeds, verdict  # noqa: E402  (the one implementation)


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


def subdirs(path):
    return sorted(d for d in os.listdir(path) if os.path.isdir(os.path.join(path, d))) if os.path.isdir(path) else []


def flights_of(path):
    """(distances, times per metre, successes) of a flights.csv; a success ended at the distance cap."""
    rows = read_rows(path)
    return ([num(r["safe_flight_distance_m"]) for r in rows], [num(r["time_per_metre_s"]) for r in rows],
            [r["end_reason"] == "distance cap" for r in rows])


ORDER = ["traditional", "improved", "tuned"]  # the baseline first, then the paper's, then ours; others after


def algo_key(name):
    return (ORDER.index(name), "") if name in ORDER else (len(ORDER), name)


def seed_key(name):
    return int(name[4:]) if name[4:].isdigit() else name


def distances_by_flight(path):
    """{flight index: safe flight distance} of a flights.csv: flight i starts at the sim's draw i."""
    return {int(r["flight"]): num(r["safe_flight_distance_m"]) for r in read_rows(path)}


class Flights:
    """The validation flights of one policy in one world: per seed (trained) or one set (reference)."""

    def __init__(self, paths):
        self.per_seed = [flights_of(p) for p in paths]  # [(d, t, ok), ...]
        self.by_flight = [distances_by_flight(p) for p in paths]  # [{flight: d}, ...], for pairing
        # A trained policy's flights are RUN/seedN/<set>/flights.csv: each seed's name.
        self.names = [os.path.basename(os.path.dirname(os.path.dirname(p))) for p in paths]

    def each_seed(self):
        """Each seed's mean flight and successes, e.g. 'seed0 41.10 (5/10), seed1 48.12 (6/10)'."""
        return ", ".join(f"{name} {sum(d) / len(d):.2f} ({sum(o)}/{len(o)})"
                         for name, (d, _, o) in zip(self.names, self.per_seed) if d)

    def seeds(self):
        return len(self.per_seed)

    def distance(self):
        """Across seeds and their shared starts (the two-level interval) when there are several seeds;
        else across flights."""
        if self.seeds() > 1:
            return mean_over_seeds(self.by_flight)
        return self.pooled()

    def pooled(self):
        return mean_ci([x for d, _, _ in self.per_seed for x in d])

    def time(self):
        return mean_ci([x for _, t, _ in self.per_seed for x in t])

    def success(self):
        ok = [x for _, _, o in self.per_seed for x in o]
        return sum(ok), len(ok)


def flight_table(lines, world_dir_flights, ref_dir, see_commands):
    """Rows of the flight table for the trained policies and the references; returns {policy: Flights}."""
    found = {}
    for algo, paths in world_dir_flights.items():
        if paths:
            found[algo] = Flights(paths)
    for ref in ("random", "reactive"):
        path = os.path.join(ref_dir, ref, "flights.csv")
        if os.path.exists(path):
            found[ref] = Flights([path])
    if not found:
        lines += ["No validation flights yet: none of the trainings that fly here has finished"
                  + (" (see Commands)." if see_commands else "."), ""]
        return found
    lines += ["| policy | seeds | flight distance (m) | success rate | pooled over flights (m) | "
              "processing time per metre (s) | each seed: mean (m) and successes |", "|---|---|---|---|---|---|---|"]
    for name, f in found.items():
        ok, n = f.success()
        label = f"{name} (reference)" if name in ("random", "reactive") else name
        lines.append(f"| {label} | {f.seeds() if name not in ('random', 'reactive') else '-'} | {fmt(f.distance(), 2)} | "
                     f"{ok}/{n} ({100.0 * ok / n:.0f} %) | {fmt(f.pooled(), 2)} | {fmt(f.time(), 4)} | "
                     f"{f.each_seed() if name not in ('random', 'reactive') else '-'} |")
    lines.append("")
    return found


def ceiling_lines(lines, found, starts_path, cap):
    """What the flights' starts allow (experiment.py reproduce: world_tool starts): a flight that never crashes
    flies min(cap, reach) from its start, or the cap where the world has no end (reach 0)."""
    if not os.path.exists(starts_path):
        return
    reach = [num(r["reach_m"]) for r in read_rows(starts_path)]
    goals = [min(cap, r) if r and r > 0 else cap for r in reach if r is not None]
    if not goals:
        return
    best = sum(goals) / len(goals)
    flown = ", ".join(f"{name} {100.0 * f.distance()[0] / best:.0f} %" for name, f in found.items()
                      if f.distance()[0] is not None)
    lines += [f"What the starts allow: a policy that never crashes flies {best:.2f} m on average from these "
              f"{len(goals)} starts (min({cap:g} m, the world's reach from each), every flight a success); "
              f"of that, the mean flight distance is: {flown}.", ""]


def interval_text(stat, unit="m"):
    m, h, n = stat
    return "n/a" if m is None else f"{m:+.2f}" + (f" ± {h:.2f}" if h is not None else "") + f" {unit}"


def verdict_lines(lines, found, goal, exploratory=False):
    """Each trained policy against the reactive rule: the paired difference on the same starts, its
    ratio, and the verdict from its interval; the goal (1.5x the reactive rule, the ratio's interval
    above 1, more successes) where asked."""
    if "reactive" not in found:
        return
    ref = found["reactive"]
    rd = ref.distance()
    rok, rn = ref.success()
    for name, f in found.items():
        if name in ("random", "reactive"):
            continue
        d = f.distance()
        ok, n = f.success()
        c = Comparison(f.by_flight, ref.by_flight[0])
        v = verdict(c.overall, c.flights)
        ratio, (rlo, rhi) = c.ratio()
        across = (f"across {f.seeds()} seeds and their {c.overall[2]} shared starts"
                  + (f", {c.df:.1f} df" if c.df is not None else "")
                  if c.level == "seeds and starts" else f"across the {c.overall[2]} paired flights of one seed")
        text = (f"- {name}: {d[0]:.2f} m against the reactive policy's {rd[0]:.2f} m, success {ok}/{n} against "
                f"{rok}/{rn}; paired difference {interval_text(c.overall)} (95 %, {across})"
                + (f", {ratio:.2f}x the reactive rule" if ratio is not None else "")
                + (f" [{rlo:.2f}, {rhi:.2f}]" if rlo is not None else "")
                + f": **{v}**" + (" (exploratory)." if exploratory else "."))
        if goal:
            met = v == "beats" and ratio >= 1.5 and rlo > 1.0 and ok / n > rok / rn
            text += " Goal (1.5x, interval above 1.0x, more successes): " + ("met." if met else "not met.")
        lines.append(text)
    lines.append("")


def algorithm_lines(lines, found, a="traditional", b="improved"):
    """b against a: across seeds and starts with two or more seeds each (each algorithm's mean with
    its two-level variance, stats.across_seeds; the variances add, which is conservative: the part
    of the starts both share is not taken off), else paired over the flights of the one seed of each."""
    if a not in found or b not in found:
        return
    fa, fb = found[a], found[b]
    flights = min(len(x) for f in (fa, fb) for x in f.by_flight)
    if fa.seeds() >= 2 and fb.seeds() >= 2:
        both = across_seeds(fa.by_flight, fb.by_flight)
        m, h, df = both if both is not None else (None, None, None)
        stat, how = (m, h, fa.seeds() + fb.seeds()), (f"95 % interval across {fa.seeds()} and {fb.seeds()} seeds and "
                                                      f"their shared starts" + (f", {df:.1f} df" if df is not None else ""))
    else:
        stat = Comparison(fb.by_flight[:1], fa.by_flight[0]).overall
        single = [x for x, f in ((a, fa), (b, fb)) if f.seeds() == 1]
        who = "each has one seed" if len(single) == 2 else f"{single[0]} has one seed"
        how = (f"paired over the {stat[2]} flights of the first seed of each; {who}, so the variation "
               "from seed to seed is not in this interval")
    lines += [f"- {b} - {a} flight distance: {interval_text(stat)} ({how}): **{verdict(stat, flights)}**.", ""]


# The paper's own figures, where its text gives them: the improvement of improved over traditional
# in Tables 2-3 (its abstract: the simpler scenario, its long corridor; the more complex, its compact
# living room) and the validation flight distances of Tables 4-5 that its text reports. None: not
# available to this project.
PAPER = {
    "long_corridor": {"r_ave": 22.88, "r_max": 101.56, "d_ave_m": 23.17, "d_max_m": 105.62,
                      "flight": {"improved": 72.8, "traditional": 42.75}},
    "compact_living_room": {"r_ave": 2.66, "r_max": 88.77, "d_ave_m": 2.05, "d_max_m": 84.68,
                            "flight": {"improved": 81.1, "traditional": None}},
}
SETTING = [
    "simulator: the paper's AirSim on Unreal Engine 4; here the project's OctoMap ray caster, in worlds of its own "
    "modelled after the paper's two (not their geometry or textures)",
    "budget: here {iterations:,} iterations per training; the paper's as PEDRA's defaults give it (150,000)",
    "camera: the paper's RGB 320x180 at 80 degrees, resized to 103x103; here a look randomised per training episode",
    "validation: here {flights} flights per policy and seed, ending at a crash, a collision or {cap} m, from the same "
    "drawn starts for every policy; the paper's number of flights and its end condition are not known here",
    "statistics: the paper gives one figure per algorithm, without an interval; here means across seeds with 95 % "
    "intervals, and R_ave, D_ave are earned while exploring, at each schedule's greedy probability",
]


def paper_lines(lines, world, per_algo, flights, settings):
    """The paper's figures beside ours for one world: Tables 2-3 as improvement of improved over
    traditional in percent, Tables 4-5 as validation distance; what differs in one line each."""
    paper = PAPER.get(world)
    if paper is None or "traditional" not in per_algo or "improved" not in per_algo:
        return
    lines += ["### Beside the paper (Tables 2-5)", "",
              "| figure | paper: improved vs traditional | here: improved vs traditional | here: improved | here: traditional |",
              "|---|---|---|---|---|"]
    for key, name in (("r_ave", "R_ave"), ("d_ave_m", "D_ave"), ("r_max", "R_max"), ("d_max_m", "D_max")):
        t, i = per_algo["traditional"][key][0], per_algo["improved"][key][0]
        ours = f"{(i - t) / abs(t) * 100:+.1f} %" if t not in (None, 0) and i is not None else "n/a"
        lines.append(f"| {name} (Tables 2-3) | {paper[key]:+.2f} % | {ours} | {fmt(per_algo['improved'][key], 2)} | "
                     f"{fmt(per_algo['traditional'][key], 2)} |")
    fl = {a: flights[a].distance() for a in ("traditional", "improved") if a in flights}
    pi, pt = paper["flight"]["improved"], paper["flight"]["traditional"]
    paper_cell = (f"{pi:g} m against {pt:g} m ({(pi / pt - 1) * 100:+.1f} %)" if pi and pt
                  else f"improved {pi:g} m (traditional not available)" if pi else "not available")
    ours = "n/a"
    if "traditional" in fl and "improved" in fl and fl["traditional"][0]:
        ours = f"{(fl['improved'][0] / fl['traditional'][0] - 1) * 100:+.1f} %"
    lines.append(f"| validation flight distance (Tables 4-5) | {paper_cell} | {ours} | "
                 f"{fmt(fl['improved'], 2) if 'improved' in fl else 'n/a'} m | "
                 f"{fmt(fl['traditional'], 2) if 'traditional' in fl else 'n/a'} m |")
    lines += ["| processing time per metre (Tables 4-5) | not available | - | "
              f"{fmt(flights['improved'].time(), 4) if 'improved' in flights else 'n/a'} s | "
              f"{fmt(flights['traditional'].time(), 4) if 'traditional' in flights else 'n/a'} s |", "",
              "What differs in the setting:", ""]
    lines += [f"- {x}".format(iterations=int(settings["iterations"]), flights=settings["flights"],
                              cap=settings["distance_cap_m"]) for x in SETTING] + [""]


CONFIG = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "config")


def preset_gamma(label):
    """The discount of the algorithm a policy's label names ("tuned", "plus_lstm", "tuned (trained on
    long_corridor)"; found as experiment.py reproduce finds it): what its Q-values estimate; None where there is
    no such algorithm (the reference policies)."""
    algo = label.split(" (")[0]
    paths = [os.path.join(CONFIG, "algorithms", algo + ".yaml"),
             os.path.join(CONFIG, "algorithms", "ablations", algo + ".yaml"), algo]
    path = next((p for p in paths if p.endswith(".yaml") and os.path.isfile(p)), None)
    if path is None:
        return None
    with open(path) as f:
        m = re.search(r"^\s*gamma:\s*([0-9.eE+-]+)", f.read(), re.M)
    return float(m.group(1)) if m else None


def action_grid():
    """(climb angles, yaw angles) in degrees of the paper's action grid (config/actions/pedra.yaml, what
    every reproduction trains with); action index = climb index * len(yaw angles) + yaw index, yaw
    positive to the left."""
    with open(os.path.join(CONFIG, "actions", "pedra.yaml")) as f:
        text = f.read()
    return tuple([float(x) for x in re.search(key + r":\s*\[([^\]]*)\]", text).group(1).split(",")]
                 for key in ("climb_angles_deg", "yaw_angles_deg"))


def steps_of(path):
    """The flights of a steps.csv (flight_steps), each a list of its rows in step order."""
    flights = {}
    for r in read_rows(path):
        flights.setdefault(int(r["flight"]), []).append(r)
    return [flights[k] for k in sorted(flights)]


def share(part, whole):
    return f"{100.0 * part / whole:.0f} %" if whole else "n/a"


def steps_beside(flights, ref_dir):
    """{policy: [steps.csv beside each of its flights.csv]} for the trained policies ({policy: [flights.csv]})
    and the reference policies in ref_dir; where flight_steps has not run, none."""
    found = {name: [p for p in (os.path.join(os.path.dirname(f), "steps.csv") for f in paths) if os.path.exists(p)]
             for name, paths in flights.items()}
    for ref in ("random", "reactive"):
        found[ref] = [p for p in [os.path.join(ref_dir, ref, "steps.csv")] if os.path.exists(p)]
    return found


def behaviour_lines(lines, out, steps, heading=None):
    """What the policies did, from their flights' steps.csv ({policy: [paths]}, first seed first): the
    actions they took, their Q-values against the discounted return that followed, how and where their
    flights ended, and the first seed's flights seen from above."""
    steps = {name: paths for name, paths in steps.items() if paths}
    if not steps:
        return
    climbs, yaws = action_grid()
    lines += [heading, ""] if heading else []
    lines += ["What the policies do, from their flights step by step (flight_steps: steps.csv beside each "
              "flights.csv). Yaw is positive to the left; a decision is one action.", "",
              "| policy | decisions | turn right | straight | turn left | climb down | level | climb up | most taken |",
              "|---|---|---|---|---|---|---|---|---|"]
    flights = {name: [f for p in paths for f in steps_of(p)] for name, paths in steps.items()}
    for name, fl in flights.items():
        acts = [int(r["action"]) for f in fl for r in f if int(r["action"]) >= 0]
        yaw = [yaws[a % len(yaws)] for a in acts]
        climb = [climbs[a // len(yaws)] for a in acts]
        top = max(sorted(set(acts)), key=acts.count) if acts else None  # ties: the lowest index
        most = (f"yaw {yaws[top % len(yaws)]:+.1f}°, climb {climbs[top // len(yaws)]:+.0f}° "
                f"({share(acts.count(top), len(acts))})" if top is not None else "n/a")
        lines.append(f"| {name} | {len(acts)} | {share(sum(y < 0 for y in yaw), len(yaw))} | "
                     f"{share(sum(y == 0 for y in yaw), len(yaw))} | {share(sum(y > 0 for y in yaw), len(yaw))} | "
                     f"{share(sum(c < 0 for c in climb), len(climb))} | {share(sum(c == 0 for c in climb), len(climb))} | "
                     f"{share(sum(c > 0 for c in climb), len(climb))} | {most} |")
    lines.append("")
    valued = {}
    for name, fl in flights.items():
        gamma = preset_gamma(name)
        if gamma is None:  # a reference policy: no Q-values
            continue
        q_first, g_first, err, q_far, q_near = [], [], [], [], []
        for f in fl:
            q = [num(r["q_value"]) for r in f]
            if not f or not all(x is not None and math.isfinite(x) for x in q[:-1]):
                continue
            r = [num(x["reward"]) for x in f]
            g = [0.0] * len(f)  # g[t]: the discounted return after decision t (rewards of observations t+1, ...)
            for t in range(len(f) - 2, -1, -1):
                g[t] = r[t + 1] + gamma * (g[t + 1] if t + 1 < len(f) - 1 else 0.0)
            q_first.append(q[0])
            if f[-1]["end_reason"] in ("crash", "collision"):  # a terminal end: g is the whole return
                g_first.append(g[0])
                err += [q[t] - g[t] for t in range(len(f) - 1)]
                q_far += [q[t] for t in range(len(f) - 1) if len(f) - 1 - t > 10]
                q_near += [q[t] for t in range(max(0, len(f) - 4), len(f) - 1)]
        if q_first:
            valued[name] = (gamma, q_first, g_first, err, q_far, q_near)
    if valued:
        lines += ["Q-values of the greedy action against the discounted return (at the preset's gamma) that followed it; "
                  "the return is whole only for flights that ended by crashing, so those are compared (they are the "
                  "flights with the lowest returns: a Q-value that is right on average lies above them). A policy "
                  "that sees a crash coming has lower Q-values just before it.", "",
                  "| policy | gamma | Q at the first decision | return after it (crashed flights) | Q - return, every decision "
                  "of a crashed flight | Q more than 10 decisions before a crash | Q in the last 3 decisions |",
                  "|---|---|---|---|---|---|---|"]
        for name, (gamma, qf, gf, err, far, near) in valued.items():
            lines.append(f"| {name} | {gamma:g} | {fmt(mean_ci(qf), 2)} | {fmt(mean_ci(gf), 2)} | {fmt(mean_ci(err), 2)} | "
                         f"{fmt(mean_ci(far), 2)} | {fmt(mean_ci(near), 2)} |")
        lines.append("")
    lines += ["How the flights ended: a *crash* is the reward's (the central depth window fell below its "
              "threshold: the camera saw it coming), a *collision* the simulator's (the body touched something, "
              "often beside or below the view). The depth score is the central window's at the last decision.", "",
              "| policy | flights | crash | collision | distance cap | timeout | distance at a crash or collision (m) "
              "| depth score at the last decision before it |", "|---|---|---|---|---|---|---|---|"]
    for name, fl in flights.items():
        ends = [f[-1]["end_reason"] for f in fl if f]
        hit = [f for f in fl if f and f[-1]["end_reason"] in ("crash", "collision")]
        lines.append(f"| {name} | {len(ends)} | {ends.count('crash')} | {ends.count('collision')} | "
                     f"{ends.count('distance cap')} | {ends.count('timeout')} | "
                     f"{fmt(mean_ci([num(f[-1]['distance_m']) for f in hit]), 2)} | "
                     f"{fmt(mean_ci([num(f[-2]['depth_score']) for f in hit if len(f) > 1]), 3)} |")
    lines.append("")
    for name, paths in steps.items():
        png = os.path.join(os.path.dirname(paths[0]), "trajectories.png")
        if os.path.exists(png):
            lines.append(f"![{name}: flights from above]({os.path.relpath(png, out)})")
    lines.append("")


def main(out):
    s = settings(out)
    cap = float(s["distance_cap_m"])
    runs = os.path.join(out, "runs")
    worlds = subdirs(runs)
    lines = ["# Reproduction report", "",
             f"Budget: {int(s['iterations']):,} iterations per training run ({s['agents']} agent(s)), camera "
             f"{s.get('camera', 'small (before the camera was recorded)')}, training looks "
             f"{s.get('appearance', 'fixed (before looks were randomised)')}; "
             f"{s['flights']} validation flights per policy, capped at {s['distance_cap_m']} m or where the world ends "
             "for that start (a flight that gets there without crashing is a success). Flight i starts at the sim's "
             "draw i (a world start moved and turned at random, seeded), the same for every policy, so the flights "
             "are independent samples.", "",
             "Intervals are 95 % Student-t confidence intervals of the mean (scipy.stats). A trained policy's flights "
             "are judged across its seeds and their shared starts when it has two or more seeds (seeds x starts, a "
             "two-way random-effects variance with Satterthwaite's degrees of freedom, never narrower than the "
             "interval over the seeds' means alone; n is then the starts), else across the flights of the one seed; "
             "training metrics across seeds (n seeds); the reference policies across flights. Verdicts come from "
             "paired differences: flight i of every policy starts at the same draw, so each policy is compared "
             "flight by flight on the same starts (scripts/stats.py, docs/evaluation.md); an interval that holds 0, "
             "or fewer than 50 flights per seed, is *undecided*. Ratios to the reactive rule count the error of its "
             "mean too (delta method).", "",
             "The claims decided in advance are the verdicts of each trained world's validation flights: each preset "
             "against the reactive rule, and improved - traditional (the paper's question). The verdicts under "
             "unseen looks and in the generalisation world are *exploratory*: many comparisons, not corrected for "
             "their number, that suggest rather than show.", ""]
    cmds = os.path.join(out, "commands.txt")
    commands = []
    if os.path.exists(cmds):
        with open(cmds) as f:
            commands = f.read().splitlines()
    if commands:
        lines += ["The commands that made these results, with what happened to each, close the report (Commands).", ""]
    for world in worlds:
        algos = sorted(subdirs(os.path.join(runs, world)), key=algo_key)
        seeds = {a: sorted(subdirs(os.path.join(runs, world, a)), key=seed_key) for a in algos}
        lines += [f"## {world}", "", "### Validation flights (Tables 4-5)", ""]
        flights = {a: [os.path.join(runs, world, a, sd, "flights", "flights.csv") for sd in seeds[a]
                       if os.path.exists(os.path.join(runs, world, a, sd, "flights", "flights.csv"))] for a in algos}
        found = flight_table(lines, flights, os.path.join(out, "reference", world), bool(commands))
        ceiling_lines(lines, found, os.path.join(out, "reference", world, "starts.csv"), cap)
        verdict_lines(lines, found, goal=True)
        algorithm_lines(lines, found)
        behaviour_lines(lines, out, steps_beside(flights, os.path.join(out, "reference", world)),
                        "### What the policies do")
        per_algo = {}
        for algo in algos:
            rows = []
            for sd in seeds[algo]:
                path = os.path.join(out, "metrics", world, algo, f"{sd}_metrics.csv")
                rows += read_rows(path) if os.path.exists(path) else []
            if rows:  # an algorithm whose trainings are still running has no column yet
                per_algo[algo] = {k: mean_ci([num(r.get(k)) for r in rows])
                                  for k in ("r_ave", "d_ave_m", "r_max", "d_max_m", "greedy_probability")}
        trained = [a for a in algos if a in per_algo]
        if trained:
            lines += ["### Training metrics (Tables 2-3: Eqs. 14-17 over the stable phase)", "",
                      "The metrics are earned while exploring: the greedy probability is the schedule's mean over "
                      "the stable phase (Eq. 6 and the linear schedule differ), so they compare learning, not "
                      "policies.", ""]
            base = trained[0]
            columns = trained + [f"{a} vs {base}" for a in trained[1:]]
            lines += ["| metric | " + " | ".join(columns) + " |", "|---" * (1 + len(columns)) + "|"]
            for key, name in (("r_ave", "R_ave"), ("d_ave_m", "D_ave (m)"), ("r_max", "R_max"), ("d_max_m", "D_max (m)"),
                              ("greedy_probability", "greedy probability")):
                cells = [fmt(per_algo[a][key]) for a in trained]
                b = per_algo[base][key][0]
                pct = []
                for a in trained[1:]:
                    v = per_algo[a][key][0]
                    pct.append(f"{(v - b) / abs(b) * 100:+.1f} %" if b not in (None, 0) and v is not None else "n/a")
                lines.append(f"| {name} | " + " | ".join(cells + pct) + " |")
            lines.append("")
        paper_lines(lines, world, per_algo, found, s)
        # The paper's figures, per algorithm from its lowest seed that has them (bag_eval's seedN_KIND.png).
        plots = []
        for algo in algos:
            for sd in seeds[algo]:
                found_plots = [(algo, sd[4:], kind, os.path.join(out, "metrics", world, algo, f"{sd}_{kind}.png"))
                               for kind in ("reward", "distance", "memory")]
                found_plots = [f for f in found_plots if os.path.exists(f[3])]
                if found_plots:
                    plots += found_plots
                    break
        if plots:
            lines += ["### Plots (per algorithm, one seed each)", ""]
            for algo, seed, kind, p in plots:
                lines.append(f"![{algo}, seed {seed}: {kind}]({os.path.relpath(p, out)})")
            lines.append("")
    if s.get("unseen_looks", "no") == "yes":
        for world in worlds:
            lines += [f"## {world} under looks never trained on (config/appearance/unseen.yaml)", ""]
            flights = {}
            for algo in sorted(subdirs(os.path.join(runs, world)), key=algo_key):
                paths = sorted(glob.glob(os.path.join(runs, world, algo, "seed*", "unseen_looks_flights",
                                                      "flights.csv")))
                if paths:
                    flights[algo] = paths
            found = flight_table(lines, flights, os.path.join(out, "reference", "unseen_looks", world), bool(commands))
            ceiling_lines(lines, found, os.path.join(out, "reference", world, "starts.csv"), cap)  # the same starts
            verdict_lines(lines, found, goal=False, exploratory=True)
            behaviour_lines(lines, out, steps_beside(flights, os.path.join(out, "reference", "unseen_looks", world)))
    unseen = s.get("unseen_world", "none")
    if unseen != "none":
        lines += [f"## Generalisation: {unseen}, a generated world no policy was trained in", ""]
        flights = {}
        for world in worlds:
            for algo in sorted(subdirs(os.path.join(runs, world)), key=algo_key):
                paths = sorted(glob.glob(os.path.join(runs, world, algo, "seed*", "unseen_flights", "flights.csv")))
                if paths:
                    flights[f"{algo} (trained on {world})"] = paths
        found = flight_table(lines, flights, os.path.join(out, "reference", "unseen"), bool(commands))
        ceiling_lines(lines, found, os.path.join(out, "reference", "unseen", "starts.csv"), cap)
        verdict_lines(lines, found, goal=False, exploratory=True)
        behaviour_lines(lines, out, steps_beside(flights, os.path.join(out, "reference", "unseen")))
    timing = os.path.join(out, "timings.csv")
    if os.path.exists(timing):
        # A training resumed after a stop has several rows: one seed's training is their sum.
        pieces = {}
        for i, r in enumerate(read_rows(timing)):
            unit = r["seed"] if r["phase"] == "train" else i  # a flight set is one row
            key = (r["phase"], r["world"], r["policy"], r.get("machine") or "not recorded", unit)
            pieces[key] = pieces.get(key, 0) + int(r["milliseconds"])
        totals = {}
        for (phase, world, policy, machine, _), ms in pieces.items():
            n, total = totals.get((phase, world, policy, machine), (0, 0))
            totals[(phase, world, policy, machine)] = (n + 1, total + ms)
        lines += ["## Wall time", "", "Training per seed (the sum of its pieces where it was stopped and resumed), "
                  "flights per set of flights; on the machine each ran on.", "",
                  "| phase | world | policy | machine | seeds or flight sets | total (s) | each (s) |",
                  "|---|---|---|---|---|---|---|"]
        for (phase, world, policy, machine), (n, ms) in sorted(totals.items()):
            lines.append(f"| {phase} | {world} | {policy} | {machine} | {n} | {ms / 1000:.0f} | {ms / 1000 / n:.1f} |")
        lines.append(f"\nAll phases: {sum(ms for _, ms in totals.values()) / 1000 / 60:.1f} min.")
    if commands:
        lines += ["", "## Commands", "", "UTC time, commit, command line; in parentheses what became of the call.", "",
                  "```"] + commands + ["```"]
    tmp = os.path.join(out, "report.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, os.path.join(out, "report.md"))


if __name__ == "__main__":
    if len(sys.argv) != 2 or not os.path.exists(os.path.join(sys.argv[1], "settings.txt")):
        sys.exit("usage: report.py OUT  (OUT: a directory written by scripts/experiment.py reproduce, with settings.txt)")
    main(sys.argv[1])
