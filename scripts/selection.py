#!/usr/bin/python3
"""The benchmark's test range is flown once, after the choice it tests is committed.

    selection.py record --report SELECTION.md --rule TEXT --policy NAME=CHECKPOINT... --out RECORD.yaml
        writes the selection record: each chosen policy's file digest, the selection report it was
        chosen from (its path and digest) and the rule it was chosen by. Commit it, then fly:
    experiment.py benchmark --range test --selection RECORD.yaml --policy NAME=CHECKPOINT...
        which calls `selection.py check` first and `selection.py mark` after the flights.

check refuses (exit 2, naming why) a record that is missing, not committed or changed since its
commit, a policy whose file is not the recorded one, a policy the record does not hold, and a
second test flight of the same record (its mark RECORD.test_flown exists) unless --force-reason
gives a reason. mark writes RECORD.test_flown (when, at which commit, which policies; every forced
reason appended) and OUT/test_protocol.md, which the test range's report prints.
"""
import argparse
import datetime
import hashlib
import os
import subprocess
import sys

import yaml


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def policies(args):
    out = {}
    for p in args:
        name, _, path = p.partition("=")
        if not name or not path:
            sys.exit(f"selection.py: --policy '{p}' is not NAME=CHECKPOINT")
        if not os.path.isfile(path):
            sys.exit(f"selection.py: --policy {name}: no file {path}")
        out[name] = path
    return out


def git(path, *args):
    d = os.path.dirname(os.path.abspath(path))
    return subprocess.run(["git", "-C", d, *args], capture_output=True, text=True)


def refuse(why):
    print(f"selection.py: the test range is not flown: {why}", file=sys.stderr)
    sys.exit(2)


def record(a):
    chosen = policies(a.policy)
    if not os.path.isfile(a.report):
        sys.exit(f"selection.py: no selection report {a.report}")
    if not a.rule.strip():
        sys.exit("selection.py: --rule must say how the policies were chosen")
    commit = git(a.out, "rev-parse", "--short", "HEAD").stdout.strip() or "?"
    rec = {"rule": a.rule.strip(),
           "selection_report": {"path": os.path.relpath(os.path.abspath(a.report), os.path.dirname(os.path.abspath(a.out))),
                                "sha256": digest(a.report)},
           "policies": {n: {"file": os.path.basename(p), "sha256": digest(p)} for n, p in chosen.items()},
           "written": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
           "commit": commit}
    tmp = a.out + ".tmp"
    with open(tmp, "w") as f:
        f.write("# A selection record (scripts/selection.py): commit it before the test range is flown.\n")
        yaml.safe_dump(rec, f, sort_keys=False)
    os.replace(tmp, a.out)
    print(f"selection.py: wrote {a.out}; commit it, then fly the test range with --selection {a.out}")


def load(path):
    if not os.path.isfile(path):
        refuse(f"no selection record {path} (scripts/selection.py record)")
    try:
        rec = yaml.safe_load(open(path))
        rec["policies"], rec["rule"], rec["selection_report"]["sha256"]
    except Exception as e:  # noqa: BLE001  (a corrupt record is refused, whatever broke)
        refuse(f"{path} is not a selection record ({e})")
    return rec


def check(a):
    rec = load(a.record)
    name = os.path.basename(a.record)
    if git(a.record, "ls-files", "--error-unmatch", name).returncode != 0:
        refuse(f"{a.record} is not committed: commit the choice before its test")
    if git(a.record, "diff", "--quiet", "HEAD", "--", name).returncode != 0:
        refuse(f"{a.record} differs from its committed version")
    report = os.path.join(os.path.dirname(os.path.abspath(a.record)), rec["selection_report"]["path"])
    if not os.path.isfile(report) or digest(report) != rec["selection_report"]["sha256"]:
        refuse(f"the selection report {report} is missing or not the one the choice was made from")
    for n, p in policies(a.policy).items():
        if n not in rec["policies"]:
            refuse(f"policy {n} is not in the selection record (it holds {', '.join(rec['policies'])})")
        if digest(p) != rec["policies"][n]["sha256"]:
            refuse(f"policy {n}'s file {p} is not the one the record chose (its digest differs)")
    mark = a.record + ".test_flown"
    if os.path.exists(mark) and not (a.force_reason or "").strip():
        refuse(f"the test range was flown for this record already ({mark}); a second flight needs --force-reason TEXT, "
               "which the report prints")
    print(f"selection.py: {a.record} holds the choice ({rec['rule']}); the test range may be flown")


def mark(a):
    rec = load(a.record)
    path = a.record + ".test_flown"
    commit = git(a.record, "rev-parse", "--short", "HEAD").stdout.strip() or "?"
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    line = f"{now} commit {commit}: test range flown for {', '.join(sorted(rec['policies']))}"
    if (a.force_reason or "").strip():
        line += f"; again, forced: {a.force_reason.strip()}"
    with open(path, "a") as f:
        f.write(line + "\n")
    flown = open(path).read().splitlines()
    text = ["## Test protocol", "",
            f"Chosen before this range was flown, by the record `{os.path.basename(a.record)}` "
            f"(commit {rec.get('commit', '?')}): {rec['rule']} (from `{rec['selection_report']['path']}`). "
            "Policies: " + ", ".join(f"{n} ({v['sha256'][:12]})" for n, v in rec["policies"].items()) + ".", ""]
    text += [f"- {x}" for x in flown]
    if len(flown) > 1:
        text += ["", f"**This range was flown {len(flown)} times for the same choice**: the reasons are above."]
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "test_protocol.md.tmp"), "w") as f:
        f.write("\n".join(text) + "\n")
    os.replace(os.path.join(a.out, "test_protocol.md.tmp"), os.path.join(a.out, "test_protocol.md"))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("record")
    r.add_argument("--report", required=True)
    r.add_argument("--rule", required=True)
    r.add_argument("--policy", action="append", required=True)
    r.add_argument("--out", required=True)
    for name in ("check", "mark"):
        c = sub.add_parser(name)
        c.add_argument("--record", required=True)
        c.add_argument("--policy", action="append", default=[])
        c.add_argument("--force-reason", default="")
        c.add_argument("--out", default=".")
    a = ap.parse_args()
    {"record": record, "check": check, "mark": mark}[a.command](a)


if __name__ == "__main__":
    main()
