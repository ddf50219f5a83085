#!/usr/bin/python3
"""uav_dqn's experiments, resumable: validation flights, the held-out benchmark, the generalisation
study and the paper's reproduction, each a subcommand (`experiment.py SUBCOMMAND --help`).

    experiment.py evaluate [evaluate.launch ARGS...]
    experiment.py benchmark --out DIR [--range selection|test] [--policy NAME=CHECKPOINT]...
    experiment.py generalize --out DIR [--algorithms "improved"] [--seeds "0"] ...
    experiment.py reproduce [--iterations N] [--seeds "0 1 2"] [--out DIR] ...
    experiment.py reindex RUN_DIR     (the bags a stopped recorder left .active, readable again)

Every launch runs on a ROS master of its own (a free port, loopback only: scripts/ros_env.sh).
What is finished is known from the files the nodes write, never from their log lines: a training
from RUN/done (the learner writes it, with its figures, after its final checkpoint), a flight set
from its flights.csv holding every flight (the flight report writes it last, whole). So a call
stopped anywhere continues where it was when it runs again with the same --out: finished pieces
are kept, a stopped training resumes from its checkpoint (resume:=true; a bag its recorder left
.active is reindexed first). The budget (max_iterations) is train.launch's unless --iterations
says otherwise.
"""
import argparse
import datetime
import fcntl
import hashlib
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
import xml.etree.ElementTree as ET

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))  # also when called through catkin_ws/src
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import free_port  # noqa: E402  (scripts/free_port.py)

_ENV = None  # the ROS environment (scripts/ros_env.sh), read once
_LAUNCHES = set()  # the roslaunch processes running now (trainings side by side: one per thread)


def fail(message, status=2):
    print(message, file=sys.stderr, flush=True)
    sys.exit(status)


def ros_env():
    """The environment scripts/ros_env.sh makes (ROS on /usr/bin/python3, the workspace, loopback
    only), after setting the workspace up if it is missing."""
    global _ENV
    if _ENV is None:
        if not os.path.isfile(os.path.join(ROOT, "catkin_ws/devel/setup.bash")):
            subprocess.run(["bash", os.path.join(ROOT, "scripts/setup.sh")], check=True)
        out = subprocess.run(["bash", "-c", 'source "$1" > /dev/null && env -0', "bash",
                              os.path.join(ROOT, "scripts/ros_env.sh")],
                             check=True, stdout=subprocess.PIPE).stdout
        _ENV = dict(kv.split("=", 1) for kv in out.decode().split("\0") if "=" in kv)
    return _ENV


def launch_default(launch_file, arg):
    """An argument's default, as the launch file (its one owner) gives it."""
    for a in ET.parse(os.path.join(ROOT, "launch", launch_file)).getroot().iter("arg"):
        if a.get("name") == arg:
            return a.get("default")
    raise KeyError(f"{launch_file} has no argument {arg}")


def launch_arg(args, name):
    """The value of NAME:=VALUE among roslaunch arguments (the last one), or None."""
    value = None
    for a in args:
        if a.startswith(name + ":="):
            value = a[len(name) + 2:]
    return value


def algorithm_file(name):
    """A preset's name (config/algorithms), an ablation's (config/algorithms/ablations) or a path,
    made absolute: the nodes run in ~/.ros."""
    if "/" in name or name.endswith(".yaml"):
        return os.path.abspath(name)
    ablation = os.path.join(ROOT, "config/algorithms/ablations", name + ".yaml")
    return ablation if os.path.isfile(ablation) else os.path.join(ROOT, "config/algorithms", name + ".yaml")


def machine():
    """The machine a phase ran on: CPU, cores, whether it has bfloat16 units (no commas: a CSV field)."""
    model = "unknown CPU"
    try:
        out = subprocess.run(["lscpu"], stdout=subprocess.PIPE, text=True).stdout
        model = next(line.split(":", 1)[1].strip() for line in out.splitlines() if line.startswith("Model name:"))
    except (OSError, StopIteration):
        pass
    with open("/proc/cpuinfo") as f:
        bf16 = re.search(r"\b(amx_bf16|avx512_bf16)\b", f.read()) is not None
    return f"{model.replace(',', '')} / {os.cpu_count()} cores / {'bfloat16 units' if bf16 else 'no bfloat16 units'}"


def command_line(subcommand, words):
    """This call's line for commands.txt: when, at which commit, what."""
    sha = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL, text=True).stdout.strip() or "unknown"
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    return f"{when} {sha} python3 scripts/experiment.py {subcommand} {' '.join(words)}\n"


def append_locked(path, line):
    """Appends a line; calls side by side on one folder take turns (its .lock)."""
    with open(path + ".lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        with open(path, "a") as f:
            f.write(line)


def flights_in(csv):
    """How many flights the flight report's CSV holds (its rows less the header); -1 without one."""
    try:
        with open(csv) as f:
            return sum(1 for _ in f) - 1
    except OSError:
        return -1


def flights_complete(directory, flights):
    """Whether DIR holds a flight set of FLIGHTS flights: the flight report writes flights.csv last."""
    return flights_in(os.path.join(directory, "flights.csv")) == int(flights)


def run_logged(cmd, log):
    """Runs CMD in the ROS environment, its output (stdout and stderr) into the file LOG; its status."""
    with open(log, "w") as out:
        return subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT, env=ros_env()).returncode


def roslaunch(launch_file, args, on_line):
    """roslaunch uav_dqn LAUNCH_FILE ARGS on a master of its own; each output line to ON_LINE. On a
    port taken before its master bound it (then nothing had started), again on another. Its status."""
    for _ in range(3):
        port = free_port.free_port()
        env = dict(ros_env(), ROS_MASTER_URI=f"http://localhost:{port}")
        p = subprocess.Popen(["roslaunch", "-p", str(port), "uav_dqn", launch_file, *args], env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, errors="replace")
        _LAUNCHES.add(p)
        taken = unstarted = False
        try:
            for line in p.stdout:
                taken |= re.search(r"Unable to start XML-RPC server, port [0-9]+ is already in use", line) is not None
                on_line(line)
                # roslaunch runs on without a node it could not start (a required one too): end it.
                if not unstarted and "cannot launch node of type" in line:
                    unstarted = True
                    on_line("experiment: a node of the launch could not be started (above): the launch is ended\n")
                    p.send_signal(signal.SIGINT)
            status = p.wait() or (1 if unstarted else 0)
        except BaseException:
            p.unread = True  # nobody reads its output now: stop_launches() drains it while it ends
            raise
        _LAUNCHES.discard(p)
        if not taken:
            return status
        on_line(f"experiment: port {port} was taken before its master started; another\n")
    return 1


def reindex_bags(run):
    """Makes every bag a stopped recorder left in RUN readable again (rosbag reindex, then drop
    .active); one that cannot be reindexed is moved aside as .broken. False when one was."""
    broken = False
    for name in sorted(os.listdir(run)):
        if not name.endswith(".bag.active"):
            continue
        bag = os.path.join(run, name)
        print(f"   reindexing {bag} (left by a stopped recorder)", flush=True)
        ok = subprocess.run(["rosbag", "reindex", f"--output-dir={run}", bag], env=ros_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode == 0
        os.replace(bag, bag[:-len(".active")] if ok else bag + ".broken")
        if not ok:
            broken = True
            print(f"   cannot reindex {bag}; moved aside as {bag}.broken", file=sys.stderr, flush=True)
    for name in os.listdir(run):
        if name.endswith(".orig.active"):
            os.remove(os.path.join(run, name))
    return not broken


def train(run, log, args):
    """One piece of a training into RUN (train.launch ARGS), resumed from its checkpoint when it has
    one; whether the training is done (the learner's RUN/done)."""
    resume = os.path.isfile(os.path.join(run, "checkpoint.pt"))
    if resume:
        reindex_bags(run)
    else:  # bags of an attempt that stopped before its first checkpoint: nothing this training continues
        for name in sorted(os.listdir(run)):
            if re.fullmatch(r"train_[0-9]+(_[0-9]+)?\.bag(\.active)?(\.broken)?", name):
                print(f"   removing {os.path.join(run, name)} (an earlier attempt's, from before any checkpoint)", flush=True)
                os.remove(os.path.join(run, name))
    with open(log, "w") as out:
        roslaunch("train.launch", [*args, f"run_dir:={run}", f"resume:={'true' if resume else 'false'}"], out.write)
    return os.path.isfile(os.path.join(run, "done"))


def next_log(run):
    """RUN/train_N.log for the Nth piece of a training."""
    pieces = sum(1 for n in os.listdir(run) if re.fullmatch(r"train_[0-9]+\.log", n))
    return os.path.join(run, f"train_{pieces}.log")


def last_iteration(log):
    """The learner's last progress line's iteration in LOG (for a message only)."""
    try:
        found = re.findall(r"learner: it ([0-9]+)", open(log, errors="replace").read())
    except OSError:
        found = []
    return found[-1] if found else "0"


# ---------------------------------------------------------------------------------------------- evaluate

_NOISE = re.compile(r"REQUIRED process \[[^]]*flight_report[^]]*\] has died|^process has (died|finished cleanly)"
                    r"|^log file: .*flight_report")


def evaluate(args, out):
    """Validation flights: evaluate.launch ARGS on a master of its own, its output into OUT (less the
    line that calls the report node's normal end a death), then one last line: where the results are,
    or why there are none. True only when every flight was flown and reported."""
    args = list(args)
    run_dir = launch_arg(args, "run_dir")
    if not run_dir:  # evaluate.launch would make one; the tool names it, to find its flights.csv
        stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
        run_dir = os.path.join(os.path.expanduser("~/uav_dqn_runs"), f"flights_{stamp}")
        args.append(f"run_dir:={run_dir}")
    run_dir = os.path.abspath(run_dir)
    wanted = launch_arg(args, "flights") or launch_default("evaluate.launch", "flights")
    started = time.time()
    roslaunch("evaluate.launch", args, lambda line: _NOISE.search(line) or out.write(line))
    csv = os.path.join(run_dir, "flights.csv")
    if not os.path.isfile(csv) or os.path.getmtime(csv) < started - 1:  # none, or one from before this call
        out.write(f"evaluate: failed: no flight was flown, {csv} was not written (the errors are above)\n")
        return False
    flown = flights_in(csv)
    if str(flown) != str(wanted):
        out.write(f"evaluate: failed: {flown} of {wanted} flights in {csv}\n")
        return False
    bag = ", flights_0.bag" if os.path.isfile(os.path.join(run_dir, "flights_0.bag")) else ""
    out.write(f"evaluate: {flown} flights; results in {run_dir} (flights.csv, flights.md{bag})\n")
    return True


def evaluate_logged(log, args):
    """evaluate() into the file LOG; True when every flight was flown. Its last line says so."""
    with open(log, "w") as out:
        return evaluate(args, out)


def last_line(path):
    with open(path, errors="replace") as f:
        lines = f.read().splitlines()
    return lines[-1] if lines else ""


def cmd_evaluate(argv):
    if argv and argv[0] in ("-h", "--help"):
        print("experiment.py evaluate [evaluate.launch ARGS...]\n\n"
              "evaluate.launch on a ROS master of its own, with an exit status that says whether every flight was\n"
              "flown and reported, and a last line that says where the results are (run_dir:=; without one, a new\n"
              "~/uav_dqn_runs/flights_TIMESTAMP). E.g.\n"
              "  experiment.py evaluate checkpoint:=results/policy/policy.pt camera:=d435 flights:=50\n"
              "  experiment.py evaluate policy:=reactive world:=compact_living_room flights:=50 run_dir:=flights/reactive")
        return 0
    bad = [a for a in argv if ":=" not in a]
    if bad:
        fail(f"experiment.py evaluate: '{bad[0]}' is not a launch argument NAME:=VALUE")
    return 0 if evaluate(argv, sys.stdout) else 1


# --------------------------------------------------------------------------------------------- benchmark

def read_suite(path, range_name):
    """The suite's settings for a range, after checking that its paper's worlds are the suite's."""
    s = yaml.safe_load(open(path))
    first, last = (int(x) for x in str(s["ranges"][range_name]).split("-"))
    if last - first + 1 < s["flights"]:
        fail(f"benchmark: the {range_name} range of {path} holds fewer worlds than flights")
    for w in s["worlds"]:
        got = hashlib.sha256(open(os.path.join(ROOT, "config/worlds", w + ".yaml"), "rb").read()).hexdigest()[:16]
        want = s.get("world_digests", {}).get(w)
        if got != want:
            fail(f"benchmark: the paper's world {w} is not suite {s['name']}'s (digest {got}, the suite pins {want}): "
                 "the world changed; make a new suite (config/benchmark) instead of comparing across it")
    return s, first, last


def parse_policies(policies, who):
    out = []
    for p in policies:
        name, sep, path = p.partition("=")
        if not sep or not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
            fail(f"{who}: --policy '{p}' is not NAME=CHECKPOINT")
        if name in ("random", "reactive", "gap"):
            fail(f"{who}: --policy name '{name}' is a reference's")
        if not os.path.isfile(path):
            fail(f"{who}: --policy {name}: no checkpoint {path}")
        out.append((name, os.path.abspath(path)))
    return out


def trained_actions(checkpoint):
    """The action grid (config/actions) the policy at CHECKPOINT was trained with: its training.yaml's
    `actions`; pedra (the paper's) when the file names none or is missing (before the presets)."""
    training = os.path.join(os.path.dirname(checkpoint), "training.yaml")
    if not os.path.isfile(training):
        return "pedra"
    try:
        t = yaml.safe_load(open(training)) or {}
    except yaml.YAMLError as e:
        fail(f"benchmark: {training} is not readable: {e}")
    return str(t.get("actions", "pedra"))


def check_actions(name, who):
    if not os.path.isfile(os.path.join(ROOT, "config/actions", name + ".yaml")):
        fail(f"{who}: --actions '{name}' is not a preset of config/actions")


def benchmark(out, range_name="selection", policies=(), references="random reactive gap",
              suite=os.path.join(ROOT, "config/benchmark/suite.yaml"), camera=None, selection=None,
              force_reason="", clean_depth=False, actions="pedra"):
    """Flies the policies and the reference rules through the suite's worlds of a range and writes
    OUT/benchmark_RANGE.md; 0 when every flight set is there and reported. The rules fly the action
    grid ACTIONS, each policy the one it was trained with."""
    if not os.path.isfile(suite):
        fail(f"benchmark: no suite file {suite}")
    check_actions(actions, "benchmark")
    for r in references.split():
        if r not in ("random", "reactive", "gap"):
            fail(f"benchmark: reference '{r}' is not random, reactive or gap")
    policies = parse_policies(policies, "benchmark")
    selection_py = ["/usr/bin/python3", os.path.join(ROOT, "scripts/selection.py")]
    policy_args = [a for name, path in policies for a in ("--policy", f"{name}={path}")]
    if range_name == "test":
        if not selection:
            fail("benchmark: --range test needs --selection RECORD.yaml: the committed choice it tests "
                 "(scripts/selection.py record)")
        if subprocess.run([*selection_py, "check", "--record", selection, "--force-reason", force_reason,
                           *policy_args]).returncode != 0:
            sys.exit(2)
    elif selection:
        fail("benchmark: --selection is for --range test")
    s, first, last = read_suite(suite, range_name)
    if camera:
        if not os.path.isfile(os.path.join(ROOT, "config/camera", camera + ".yaml")):
            fail(f"benchmark: --camera '{camera}' is not a preset of config/camera")
    else:
        camera = s["camera"]
    for family in s["families"]:
        want = s["digests"][range_name][family]
        got = subprocess.run(["rosrun", "uav_dqn", "world_tool", "digest", f"{family}:{first}-{last}"], env=ros_env(),
                             stdout=subprocess.PIPE, text=True).stdout.strip()
        if got != want:
            fail(f"benchmark: the generator's {family}:{first}-{last} worlds are not suite {s['name']}'s (digest {got}, "
                 f"the suite pins {want}): the generator changed; make a new suite (config/benchmark) instead of "
                 "comparing across it")
    os.makedirs(out, exist_ok=True)
    out = os.path.abspath(out)
    flights = s["flights"]
    print(f"benchmark: suite {s['name']}, {range_name} range ({first}-{last}), {flights} flights per world, camera "
          f"{camera}{' (its true depth)' if clean_depth else ''}, the rules' actions {actions}, into {out}", flush=True)

    def fly(directory, world, policy_args):
        if flights_complete(directory, flights):
            return True
        shutil.rmtree(directory, ignore_errors=True)
        os.makedirs(os.path.dirname(directory), exist_ok=True)
        t0 = time.time()
        ok = evaluate_logged(directory + ".log", [
            f"world:={world}", f"seed:={s['seed']}", f"flights:={flights}", f"distance_cap_m:={s['distance_cap_m']}",
            f"camera:={camera}", f"appearance:={s['appearance']}", f"clean_depth:={'true' if clean_depth else 'false'}",
            "record_observations:=false", f"run_dir:={directory}", *policy_args])
        if not ok:
            print(f"benchmark: flights failed, see {directory}.log", file=sys.stderr, flush=True)
            with open(directory + ".log", errors="replace") as f:
                print("".join(f.readlines()[-3:]), end="", file=sys.stderr, flush=True)
            return False
        print(f"  {last_line(directory + '.log')} [{round(time.time() - t0)} s]", flush=True)
        return True

    ok = True
    for family in [*s["families"], *s["worlds"]]:
        if family in s["families"]:
            world, key = f"{family}:{first}-{first + flights - 1}", f"{range_name}/{family}"
        else:
            world, key = family, f"worlds/{family}"
        print(f"== {world}", flush=True)
        for r in references.split():
            ok &= fly(os.path.join(out, key, r), world, [f"policy:={r}", f"label:={r}", f"actions:={actions}"])
        for name, path in policies:
            ok &= fly(os.path.join(out, key, name), world,
                      [f"checkpoint:={path}", f"label:={name}", f"actions:={trained_actions(path)}"])
    if range_name == "test" and ok:  # flown: the record is marked (a second flight needs a reason)
        ok &= subprocess.run([*selection_py, "mark", "--record", selection, "--force-reason", force_reason,
                              "--out", out]).returncode == 0
    report = ["/usr/bin/python3", os.path.join(ROOT, "scripts/benchmark_report.py"), "--suite", suite, "--range",
              range_name, "--camera", camera, *(["--clean-depth"] if clean_depth else []), "--actions", actions, "--out", out]
    ok &= subprocess.run(report).returncode == 0
    return 0 if ok else 1


def cmd_benchmark(argv):
    ap = argparse.ArgumentParser(
        prog="experiment.py benchmark", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="The held-out benchmark: flies trained policies and the reference policies (random, reactive, gap)\n"
        "through the suite's worlds (config/benchmark/suite.yaml): 50 flights in the worlds FIRST..FIRST+49 of each\n"
        "generator family, from seed ranges no training draws, and 50 in each of the paper's worlds; the same starts\n"
        "for every policy. Then OUT/benchmark_RANGE.md: per world and overall, each policy's mean flight with its\n"
        "95 % interval, its successes, and its paired difference to the reactive and the gap rule with the verdicts.\n"
        "Flights already in OUT are kept: a new policy costs only its own flights. The suite's generated worlds are\n"
        "checked against its digests first: a generator that changed stops the benchmark (exit 2).",
        epilog="e.g. experiment.py benchmark --out bench --camera d435 --policy shipped=results/policy/policy.pt")
    ap.add_argument("--out", required=True)
    ap.add_argument("--range", default="selection", choices=["selection", "test"],
                    help="selection: for choosing, as often as needed; test: for the claims, flown once for a "
                    "committed selection record (--selection), which it marks flown")
    ap.add_argument("--policy", action="append", default=[], metavar="NAME=CHECKPOINT")
    ap.add_argument("--references", default="random reactive gap")
    ap.add_argument("--suite", default=os.path.join(ROOT, "config/benchmark/suite.yaml"))
    ap.add_argument("--camera", help="fly every policy, the reference rules too, with this camera preset (d435: the "
                    "depth camera model); use its own --out: flights of two cameras do not mix")
    ap.add_argument("--selection", metavar="RECORD.yaml", help="the committed choice the test range tests "
                    "(scripts/selection.py record)")
    ap.add_argument("--force-reason", default="", help="why a record's test range is flown a second time (the report "
                    "prints it)")
    ap.add_argument("--clean-depth", action="store_true", help="fly with the true depth (the depth camera model off)")
    ap.add_argument("--actions", default="pedra", help="the reference rules' action grid (config/actions); each policy "
                    "flies the one it was trained with (its training.yaml's); use its own --out for another grid")
    a = ap.parse_args(argv)
    return benchmark(a.out, a.range, a.policy, a.references, a.suite, a.camera, a.selection, a.force_reason,
                     a.clean_depth, a.actions)


# -------------------------------------------------------------------------------------------- generalize

def positive(text):
    if not re.fullmatch(r"[1-9][0-9]*", text):
        raise argparse.ArgumentTypeError(f"'{text}' is not a positive integer")
    return int(text)


def seeds(text):
    for s in text.split():
        if not re.fullmatch(r"[0-9]+", s):
            raise argparse.ArgumentTypeError(f"seed '{s}' is not a non-negative integer")
    return text.split()


def check_algorithms(names, who):
    for a in names:
        if not os.path.isfile(algorithm_file(a)):
            fail(f"{who}: no algorithm '{a}' ({algorithm_file(a)})")


def copy_files(src, dst, rel_paths):
    for rel in rel_paths:
        os.makedirs(os.path.dirname(os.path.join(dst, rel)), exist_ok=True)
        shutil.copy2(os.path.join(src, rel), os.path.join(dst, rel))


def files_under(top, keep, prune=()):
    """Paths relative to TOP of the files under it that KEEP(rel) accepts, folders in PRUNE skipped."""
    found = []
    for d, dirs, files in os.walk(top):
        rel_dir = os.path.relpath(d, top)
        dirs[:] = sorted(x for x in dirs if os.path.normpath(os.path.join(rel_dir, x)) not in prune)
        for f in sorted(files):
            rel = os.path.normpath(os.path.join(rel_dir, f))
            if keep(rel):
                found.append(rel)
    return found


def cmd_generalize(argv):
    ap = argparse.ArgumentParser(
        prog="experiment.py generalize", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Policies that fly where they were never trained, end to end: trains each algorithm and seed on a set\n"
        "of worlds (the generator's families over the suite's training range and the paper's two worlds), computes\n"
        "each training's metrics from its bags, then flies every trained policy and the reference policies through\n"
        "the benchmark's selection range beside the --compare policies. The test range is not flown here: choose on\n"
        "the selection range, commit the choice (scripts/selection.py record), then fly it with\n"
        "experiment.py benchmark --range test --selection RECORD (docs/evaluation.md).")
    ap.add_argument("--out", required=True)
    ap.add_argument("--algorithms", default="improved", help="presets' or ablations' names (config/algorithms, "
                    "config/algorithms/ablations) or YAML paths (named by the file's stem)")
    ap.add_argument("--seeds", type=seeds, default=["0"])
    ap.add_argument("--iterations", type=positive, help="the budget (default: train.launch's max_iterations)")
    ap.add_argument("--worlds", default="rooms:0-899999 corridor:0-899999 hall:0-899999 office:0-899999 "
                    "long_corridor compact_living_room")
    ap.add_argument("--compare", action="append", default=[], metavar="NAME=CHECKPOINT")
    ap.add_argument("--results", help="copies what is worth committing (commands, timings, metrics CSVs and plots, the "
                    "benchmark reports and flights.csv files; no bags, no checkpoints) into this folder")
    ap.add_argument("--torch-threads", type=positive, default=1)
    ap.add_argument("--precision", default="float32", choices=["float32", "bfloat16", "auto"])
    ap.add_argument("--suite", default=os.path.join(ROOT, "config/benchmark/suite.yaml"))
    ap.add_argument("--camera", default="pedra", help="train and fly with this camera preset (d435: the depth camera "
                    "model, drawn per episode in training, nominal in the flights)")
    ap.add_argument("--actions", default="pedra", help="train with this action grid (config/actions; training.yaml "
                    "records it, the policies' flights use it; the reference rules fly the paper's, pedra)")
    a = ap.parse_args(argv)
    check_algorithms(a.algorithms.split(), "generalize")
    check_actions(a.actions, "generalize")
    iterations = a.iterations or int(launch_default("train.launch", "max_iterations"))
    os.makedirs(a.out, exist_ok=True)
    out = os.path.abspath(a.out)
    with open(os.path.join(out, "commands.txt"), "a") as f:
        f.write(command_line("generalize", [
            "--algorithms", shlex.quote(a.algorithms), "--seeds", shlex.quote(" ".join(a.seeds)), "--iterations",
            str(iterations), "--worlds", shlex.quote(a.worlds), "--camera", a.camera,
            *(["--actions", a.actions] if a.actions != "pedra" else []), "--precision", a.precision,
            "--torch-threads", str(a.torch_threads), "--out", out]))
    where = machine()
    timings = os.path.join(out, "timings.csv")
    if not os.path.isfile(timings):
        with open(timings, "w") as f:
            f.write("phase,algorithm,seed,milliseconds,machine\n")
    ros_env()
    ok, policies = True, []
    for algo_arg in a.algorithms.split():
        algo = os.path.splitext(os.path.basename(algo_arg))[0]
        for seed in a.seeds:
            run = os.path.join(out, algo, f"seed{seed}")
            os.makedirs(run, exist_ok=True)
            if not os.path.isfile(os.path.join(run, "done")):
                log = next_log(run)
                resumed = os.path.isfile(os.path.join(run, "checkpoint.pt"))
                print(f"== train {algo} seed {seed} on the set ({'resumed' if resumed else 'from zero'}), log {log}",
                      flush=True)
                t0 = time.time()
                done = train(run, log, [
                    f"world:={a.worlds}", f"algorithm:={algorithm_file(algo_arg)}", f"seed:={seed}",
                    f"max_iterations:={iterations}", f"camera:={a.camera}", f"actions:={a.actions}",
                    "appearance:=randomized",
                    f"torch_threads:={a.torch_threads}", f"precision:={a.precision}"])
                append_locked(timings, f"train,{algo},{seed},{round((time.time() - t0) * 1000)},{where}\n")
                if not done:
                    print(f"generalize: {algo} seed {seed} stopped at iteration {last_iteration(log)} of {iterations} "
                          f"(see {log}); the same command resumes it", file=sys.stderr, flush=True)
                    ok = False
                    continue
            if not os.path.isdir(os.path.join(run, "metrics")):
                if run_logged(["rosrun", "uav_dqn", "bag_eval", run, "--out", os.path.join(run, "metrics"), "--labels",
                               f"{algo}_seed{seed}"], os.path.join(run, "bag_eval.log")) != 0:
                    print(f"generalize: bag_eval failed for {run} (see {run}/bag_eval.log)", file=sys.stderr, flush=True)
                    ok = False
            policies.append(f"{algo}_seed{seed}={run}/checkpoint.pt")
    if not ok:
        fail("generalize: not every training is done: no benchmark flights yet", 1)
    t0 = time.time()
    status = benchmark(os.path.join(out, "benchmark"), "selection", policies + a.compare, suite=a.suite, camera=a.camera)
    append_locked(timings, f"benchmark_selection,-,-,{round((time.time() - t0) * 1000)},{where}\n")
    if a.results:
        results = os.path.abspath(a.results)
        copy_files(out, results, ["commands.txt", "timings.csv"])
        copy_files(os.path.join(out, "benchmark"), results,
                   [f for f in os.listdir(os.path.join(out, "benchmark")) if re.fullmatch(r"benchmark_.*\.md", f)])
        copy_files(out, results, files_under(out, lambda r: "/metrics/" in r and r.endswith((".csv", ".png", ".md")),
                                             prune={"benchmark"}))
        copy_files(out, results, files_under(out, lambda r: r.startswith("benchmark/") and
                                             os.path.basename(r) == "flights.csv"))
        print(f"generalize: results copied into {results}", flush=True)
    return status


# --------------------------------------------------------------------------------------------- reproduce

RESULT_FILES = {"report.md", "settings.txt", "commands.txt", "timings.csv", "flights.csv", "flights.md", "steps.csv",
                "trajectories.png", "starts.csv"}


def copy_results(src, dst):
    """What is worth committing (report, settings, commands, timings, metrics and plots, flights; no
    bags, no checkpoints, nothing under a results folder's policy/ or archive/), from SRC into DST."""
    copy_files(src, dst, files_under(src, lambda r: os.path.basename(r) in RESULT_FILES or r.startswith("metrics/"),
                                     prune={"archive", "policy"}))


def cmd_reproduce(argv):
    ap = argparse.ArgumentParser(
        prog="experiment.py reproduce", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="The paper's comparison, end to end: trains every algorithm on every world for every seed, flies the\n"
        "validation flights of each trained policy and of the two reference policies (random, reactive) in its world,\n"
        "in its world under looks never drawn in training (config/appearance/unseen.yaml) and in a generated world\n"
        "none of them saw, computes the training metrics from the bags, and writes OUT/report.md with the Tables 2-5\n"
        "analogues (mean and 95 % confidence interval), the verdicts and the plots. A later call with other --seeds,\n"
        "--worlds or --algorithms adds them to the same report (one budget per folder: settings.txt).\n"
        "Defaults: the paper's camera and float32 arithmetic on every CPU (auto would pick bfloat16 where the CPU has\n"
        "bfloat16 units, and the seeds of one report would then differ in more than their seed).")
    ap.add_argument("--iterations", type=positive, help="the budget (default: train.launch's max_iterations)")
    ap.add_argument("--seeds", type=seeds, default=["0", "1", "2"])
    ap.add_argument("--worlds", default="long_corridor compact_living_room")
    ap.add_argument("--algorithms", default="traditional improved tuned")
    ap.add_argument("--ablations", action="store_true", help="also the four one-change ablations")
    ap.add_argument("--flights", type=positive, default=10)
    ap.add_argument("--distance-cap", default="100")
    ap.add_argument("--unseen-world", default="random:7", help="FAMILY:SEED, or none")
    ap.add_argument("--unseen-looks", default="yes", choices=["yes", "no"])
    ap.add_argument("--camera", default="pedra")
    ap.add_argument("--appearance", default="randomized", choices=["randomized", "fixed"])
    ap.add_argument("--agents", type=positive, default=1)
    ap.add_argument("--out")
    ap.add_argument("--results", help="copies what is worth committing (report, settings, commands, timings, metrics, "
                    "flights.csv/md, steps.csv, trajectories.png; no bags, no checkpoints) into this folder")
    ap.add_argument("--from", dest="from_dir", help="starts a new --out from such a folder (a committed results/): its "
                    "seeds are kept (not trained again) and reported with the seeds this call trains")
    ap.add_argument("--jobs", type=positive, default=1, help="trainings at once (each takes its learner's threads and "
                    "about 0.4 of a core); the validation flights always run one at a time, after every training")
    ap.add_argument("--torch-threads", type=positive, default=2)
    ap.add_argument("--precision", default="float32", choices=["float32", "bfloat16", "auto"])
    a = ap.parse_args(argv)
    if not re.fullmatch(r"[0-9]+([.][0-9]+)?", a.distance_cap):
        fail(f"reproduce: --distance-cap '{a.distance_cap}' is not a number")
    iterations = a.iterations or int(launch_default("train.launch", "max_iterations"))
    algorithms = a.algorithms.split()
    if a.ablations:
        algorithms += ["plus_feature_noise", "plus_lstm", "plus_prioritized", "plus_dynamic_exploration"]
    out = os.path.abspath(a.out or os.path.expanduser(
        "~/uav_dqn_runs/reproduce_" + datetime.datetime.now().strftime("%Y%m%d-%H%M%S")))
    from_dir = os.path.abspath(a.from_dir) if a.from_dir else None
    if from_dir:
        if not os.path.isfile(os.path.join(from_dir, "settings.txt")):
            fail(f"reproduce: --from {from_dir} holds no settings.txt: not a results folder")
        if os.path.isfile(os.path.join(out, "settings.txt")):
            fail(f"reproduce: --from starts a new reproduction, but {out} holds one")
    results = os.path.abspath(a.results) if a.results else None
    check_algorithms(algorithms, "reproduce")
    os.makedirs(out, exist_ok=True)
    ros_env()
    where = machine()
    timings = os.path.join(out, "timings.csv")
    if not os.path.isfile(timings):
        with open(timings, "w") as f:
            f.write("phase,world,policy,seed,milliseconds,machine\n")
    budget = "\n".join([f"iterations={iterations}", f"flights={a.flights}", f"distance_cap_m={a.distance_cap}",
                        f"agents={a.agents}", f"unseen_world={a.unseen_world}", f"unseen_looks={a.unseen_looks}",
                        f"camera={a.camera}", f"appearance={a.appearance}", f"precision={a.precision}"])

    def settings_of(folder):
        return open(os.path.join(folder, "settings.txt")).read().rstrip("\n")

    if from_dir:
        if settings_of(from_dir) != budget:
            fail(f"reproduce: {from_dir} was made with other settings:\n{settings_of(from_dir)}\n"
                 "(use those to add seeds to it)")
        copy_results(from_dir, out)
    if os.path.isfile(os.path.join(out, "settings.txt")) and settings_of(out) != budget:
        fail(f"reproduce: {out} was made with other settings:\n{settings_of(out)}\n(use those, or another --out)")
    with open(os.path.join(out, "settings.txt"), "w") as f:
        f.write(budget + "\n")
    with open(os.path.join(out, "commands.txt"), "a") as f:
        f.write(command_line("reproduce", [
            "--iterations", str(iterations), "--seeds", shlex.quote(" ".join(a.seeds)), "--worlds", shlex.quote(a.worlds),
            "--algorithms", shlex.quote(" ".join(algorithms)), "--flights", str(a.flights), "--distance-cap",
            a.distance_cap, "--unseen-world", a.unseen_world, "--unseen-looks", a.unseen_looks, "--camera", a.camera,
            "--appearance", a.appearance, "--agents", str(a.agents), "--jobs", str(a.jobs), "--torch-threads",
            str(a.torch_threads), "--precision", a.precision, *(["--from", from_dir] if from_dir else []), "--out", out,
            *(["--results", results] if results else [])]))
    def timed(phase, world, policy, seed, t0):
        append_locked(timings, f"{phase},{world},{policy},{seed},{round((time.time() - t0) * 1000)},{where}\n")

    def forget_training_time(world, algo, seed):
        """A training that starts over from zero replaces the one of that seed: the time timed for the
        old one (here, or in a folder copied by --from) leaves timings.csv."""
        with open(timings + ".lock", "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            lines = open(timings).readlines()
            keep = [l for l in lines if l.split(",")[:4] != ["train", world, algo, seed]]
            with open(timings + ".tmp", "w") as f:
                f.writelines(keep)
            os.replace(timings + ".tmp", timings)

    def run_of(world, algo, seed):
        return os.path.join(out, "runs", world, algo, f"seed{seed}")

    def imported(run):  # a seed copied by --from: its flights, but neither a training nor a checkpoint here
        return (os.path.isfile(os.path.join(run, "flights/flights.csv")) and not os.path.isfile(os.path.join(run, "done"))
                and not os.path.isfile(os.path.join(run, "checkpoint.pt")))

    def train_seed(world, algo, seed):
        run = run_of(world, algo, seed)
        if os.path.isfile(os.path.join(run, "checkpoint.pt")):
            print(f"== resume {algo} on {world}, seed {seed}, from its last checkpoint", flush=True)
        else:
            print(f"== train {algo} on {world}, seed {seed}, {iterations} iterations", flush=True)
            shutil.rmtree(run, ignore_errors=True)
            os.makedirs(run)
            forget_training_time(world, algo, seed)
        log = next_log(run)
        t0 = time.time()
        done = train(run, log, [
            f"world:={world}", f"algorithm:={algorithm_file(algo)}", f"seed:={seed}", f"agents:={a.agents}",
            f"max_iterations:={iterations}", f"camera:={a.camera}", f"appearance:={a.appearance}",
            f"torch_threads:={a.torch_threads}", f"precision:={a.precision}"])
        timed("train", world, algo, seed, t0)
        if not done:
            print(f"reproduce: the training of {algo} on {world}, seed {seed}, stopped at iteration {last_iteration(log)} "
                  f"of {iterations} (see {log}); the same command resumes it", file=sys.stderr, flush=True)
        return done

    # First every training that is not done, up to --jobs at once (each on a master of its own), then
    # the validation flights one at a time, so that nothing else runs beside a flight whose processing
    # time per metre is measured. Once a training failed or was stopped, no new one starts.
    trainings = [(w, al, s) for w in a.worlds.split() for al in algorithms for s in a.seeds]
    running, failed = [], []

    def job(t):
        if not train_seed(*t):
            failed.append(t)

    for t in trainings:
        run = run_of(*t)
        if imported(run):
            print(f"== {t[1]} on {t[0]}, seed {t[2]}: kept as imported{' from ' + from_dir if from_dir else ''} "
                  "(not trained again)", flush=True)
            continue
        if os.path.isfile(os.path.join(run, "done")):
            continue
        while len([th for th in running if th.is_alive()]) >= a.jobs:
            time.sleep(0.5)
        if failed:
            break
        th = threading.Thread(target=job, args=(t,))
        th.start()
        running.append(th)
    for th in running:
        th.join()
    for t in trainings:
        run = run_of(*t)
        if not imported(run) and not os.path.isfile(os.path.join(run, "done")):
            fail(f"reproduce: {t[1]} on {t[0]}, seed {t[2]}, is not trained (its message is above); no flights", 1)

    # Calls side by side on one --out (other seeds or algorithms of a world): their flights, the
    # reference flights of the world they share and the report, one call after the other (held to the end).
    lock = open(os.path.join(out, ".flights.lock"), "a")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        print(f"== waiting for another call on {out} to end its flights and report", flush=True)
        fcntl.flock(lock, fcntl.LOCK_EX)

    eval_seed = 1000  # the validation's start draws: the same for every policy of a world

    def fly(directory, log, world, label, extra):
        """Validation flights into DIR unless they are there, and what each flight did (steps.csv)."""
        if not flights_complete(directory, a.flights):
            print(f"== fly {label} on {world}: {a.flights} validation flights", flush=True)
            shutil.rmtree(directory, ignore_errors=True)
            os.makedirs(os.path.dirname(directory), exist_ok=True)
            t0 = time.time()
            ok = evaluate_logged(log, [f"world:={world}", f"label:={label}", f"seed:={eval_seed}", f"flights:={a.flights}",
                                       f"distance_cap_m:={a.distance_cap}", "record_observations:=false",
                                       f"run_dir:={directory}", f"camera:={a.camera}", *extra])
            timed("fly", world, label, "-", t0)
            if not ok:
                fail(f"validation flights failed; see {log}", 1)
        # Flights copied by --from have no bag.
        if not os.path.isfile(os.path.join(directory, "steps.csv")) and os.path.isfile(os.path.join(directory, "flights_0.bag")):
            with open(log, "a") as f:
                if subprocess.run(["rosrun", "uav_dqn", "flight_steps", directory, "--label", label, "--world", world],
                                  env=ros_env(), stdout=f, stderr=subprocess.STDOUT).returncode != 0:
                    fail(f"flight_steps failed; see {log}", 1)

    def starts_of(csv, world):
        """Where the validation flights of a world start and how far the world lets each get."""
        if os.path.isfile(csv):
            return
        os.makedirs(os.path.dirname(csv), exist_ok=True)
        with open(csv + ".tmp", "w") as f:
            status = subprocess.run(["rosrun", "uav_dqn", "world_tool", "starts", world, str(eval_seed), str(a.flights),
                                     *(["--small"] if a.camera == "small" else [])], env=ros_env(), stdout=f).returncode
        if status == 0:
            os.replace(csv + ".tmp", csv)

    for world in a.worlds.split():
        for algo in algorithms:
            for seed in a.seeds:
                run = run_of(world, algo, seed)
                if imported(run):
                    continue
                ckpt = [f"checkpoint:={run}/checkpoint.pt"]
                fly(f"{run}/flights", f"{run}/flights.log", world, algo, ckpt)
                if a.unseen_looks != "no":
                    fly(f"{run}/unseen_looks_flights", f"{run}/unseen_looks_flights.log", world, algo,
                        ckpt + ["appearance:=unseen"])
                if a.unseen_world != "none":
                    fly(f"{run}/unseen_flights", f"{run}/unseen_flights.log", a.unseen_world, algo, ckpt)
                # The training metrics and the paper's figures from the run's bags, once per training:
                # seedN.txt, written last, says they are there (read again when a file it sums up is missing).
                metrics = os.path.join(out, "metrics", world, algo)
                summary = os.path.join(metrics, f"seed{seed}.txt")
                made = all(os.path.isfile(os.path.join(metrics, f"seed{seed}_{f}"))
                           for f in ("episodes.csv", "metrics.csv", "reward.png", "distance.png"))
                if (not made or not os.path.isfile(summary)
                        or os.path.getmtime(summary) <= os.path.getmtime(os.path.join(run, "done"))):
                    os.makedirs(metrics, exist_ok=True)
                    with open(summary + ".tmp", "w") as f:
                        if subprocess.run(["rosrun", "uav_dqn", "bag_eval", run, "--labels", f"seed{seed}", "--out",
                                           metrics], env=ros_env(), stdout=f).returncode != 0:
                            fail(f"reproduce: bag_eval failed for {run}", 1)
                    os.replace(summary + ".tmp", summary)
        starts_of(os.path.join(out, "reference", world, "starts.csv"), world)
        if a.unseen_world != "none":
            starts_of(os.path.join(out, "reference/unseen/starts.csv"), a.unseen_world)
        for policy in ("random", "reactive"):
            ref = os.path.join(out, "reference")
            fly(f"{ref}/{world}/{policy}", f"{ref}/{world}/{policy}.log", world, policy, [f"policy:={policy}"])
            if a.unseen_looks != "no":
                fly(f"{ref}/unseen_looks/{world}/{policy}", f"{ref}/unseen_looks/{world}/{policy}.log", world, policy,
                    [f"policy:={policy}", "appearance:=unseen"])
            if a.unseen_world != "none":
                fly(f"{ref}/unseen/{policy}", f"{ref}/unseen/{policy}.log", a.unseen_world, policy, [f"policy:={policy}"])

    if subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "scripts/report.py"), out]).returncode != 0:
        fail("reproduce: report.py failed", 1)
    print(f"report: {out}/report.md", flush=True)
    if results:
        copy_results(out, results)
        print(f"results: {results}", flush=True)
    return 0


def cmd_reindex(argv):
    if len(argv) != 1 or not os.path.isdir(argv[0]):
        fail("usage: experiment.py reindex RUN_DIR  (makes every bag a stopped recorder left .active readable again)")
    return 0 if reindex_bags(argv[0]) else 1


SUBCOMMANDS = {"evaluate": cmd_evaluate, "benchmark": cmd_benchmark, "generalize": cmd_generalize,
               "reproduce": cmd_reproduce, "reindex": cmd_reindex}


def interrupted(signum, frame):
    """SIGTERM (timeout, a stopped session) as Ctrl-C: the launch running now shuts down cleanly."""
    raise KeyboardInterrupt


def main():
    sys.stdout.reconfigure(line_buffering=True)
    signal.signal(signal.SIGTERM, interrupted)
    if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0
    if len(sys.argv) < 2 or sys.argv[1] not in SUBCOMMANDS:
        what = f"unknown subcommand '{sys.argv[1]}'" if len(sys.argv) > 1 else "a subcommand is needed"
        print(f"experiment.py: {what}\n\n{__doc__.strip()}", file=sys.stderr)
        return 2
    try:
        return SUBCOMMANDS[sys.argv[1]](sys.argv[2:])
    except KeyboardInterrupt:
        stop_launches()
        print(f"experiment.py {sys.argv[1]}: stopped; the same command continues where it was", file=sys.stderr)
        return 130


def stop_launches():
    """Every launch still running (a training's final checkpoint included) ends as on Ctrl-C."""
    running = list(_LAUNCHES)
    for p in running:
        p.send_signal(signal.SIGINT)
        if getattr(p, "unread", False):
            threading.Thread(target=p.stdout.read, daemon=True).start()
    for p in running:
        try:
            p.wait(timeout=60)
        except subprocess.TimeoutExpired:
            p.kill()


if __name__ == "__main__":
    sys.exit(main())
