#!/usr/bin/env python3
"""The JSON queries of .ci/cli-checks, with Python's standard library only (python3 is on every
machine here; jq is not guaranteed):

  summary_json.py valid FILE          exit 0 if FILE parses as JSON
  summary_json.py same A B            exit 0 if A and B agree except for the run-describing keys
                              (parameters, metadata, run); prints the first difference otherwise
  summary_json.py ratio A B KEY       prints B[KEY] / A[KEY]
  summary_json.py metadata FILE VERSION
                              exit 0 if FILE's `metadata` records the run: crate_version ==
                              VERSION, created_utc an ISO 8601 UTC time, the command line, the
                              solver with finite positive tolerances, and the parameters;
                              prints what is missing otherwise
"""
import json
import math
import re
import sys

IGNORED = ("parameters", "metadata", "run")


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def metadata_problems(summary, version):
    m = summary.get("metadata")
    if not isinstance(m, dict):
        return ["no `metadata` object"]
    problems = []
    if m.get("crate_version") != version:
        problems.append(f"crate_version {m.get('crate_version')!r}, expected {version!r}")
    if not re.fullmatch(r"\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}Z", str(m.get("created_utc"))):
        problems.append(f"created_utc {m.get('created_utc')!r} is not YYYY-MM-DDThh:mm:ssZ")
    cmd = m.get("command_line")
    if not (isinstance(cmd, list) and cmd and all(isinstance(a, str) for a in cmd)):
        problems.append(f"command_line {cmd!r} is not a non-empty list of strings")
    solver = m.get("solver")
    if not isinstance(solver, dict) or not solver.get("method"):
        problems.append(f"solver {solver!r} names no method")
    else:
        for k in ("rtol", "atol"):
            v = solver.get(k)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                problems.append(f"solver.{k} = {v!r}, expected a finite number > 0")
    if "parameters_file" not in m:
        problems.append("no parameters_file (null when the defaults ran)")
    if not (isinstance(m.get("parameters"), dict) and m["parameters"]):
        problems.append("parameters is not a non-empty object")
    return problems


def main(argv):
    cmd = argv[1] if len(argv) > 1 else ""
    try:
        if cmd == "valid" and len(argv) == 3:
            load(argv[2])
            return 0
        if cmd == "same" and len(argv) == 4:
            a, b = load(argv[2]), load(argv[3])
            for d in (a, b):
                for k in IGNORED:
                    d.pop(k, None)
            if a == b:
                return 0
            for k in sorted(set(a) | set(b)):
                if a.get(k) != b.get(k):
                    print(f"key {k}: {str(a.get(k))[:200]} vs {str(b.get(k))[:200]}")
                    break
            return 1
        if cmd == "metadata" and len(argv) == 4:
            problems = metadata_problems(load(argv[2]), argv[3])
            for p in problems:
                print(p)
            return 1 if problems else 0
        if cmd == "ratio" and len(argv) == 5:
            print(repr(load(argv[3])[argv[4]] / load(argv[2])[argv[4]]))
            return 0
    except (OSError, ValueError, KeyError, TypeError, ZeroDivisionError) as e:
        print(f"unreadable: {e}")
        return 1
    print(__doc__)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
