#!/usr/bin/env python3
"""Joins the CSVs of a benchmark's slices: python3 bench/merge.py A.csv B.csv ... > ALL.csv

Every input must have the same columns. Rows are keyed by the plan's key
columns (from A.csv.plan.json, which `--slice` writes); a key seen twice is
kept once (the first). When the inputs have plans, they must be the same
plan, and every run of it must be present: else merge.py names the missing
runs and exits 1. Standard library only."""
import argparse
import csv
import json
import os
import sys


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csvs", nargs="+", help="the slices' CSVs")
    a = p.parse_args()
    header, plan, rows, seen = None, None, [], set()
    for path in a.csvs:
        plan_path = path + ".plan.json"
        if os.path.exists(plan_path):
            with open(plan_path) as f:
                this = json.load(f)
            if plan is None:
                plan = this
            elif (this["key"], this["runs"]) != (plan["key"], plan["runs"]):
                sys.exit(f"merge: {path} belongs to another plan than {a.csvs[0]}")
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            if header is None:
                header = reader.fieldnames
            elif reader.fieldnames != header:
                sys.exit(f"merge: {path} has other columns than {a.csvs[0]}")
            for row in reader:
                key = tuple(row[k] for k in plan["key"]) if plan else tuple(row.values())
                if key not in seen:
                    seen.add(key)
                    rows.append(row)
    if plan:
        missing = [r for r in plan["runs"] if tuple(r) not in seen]
        if missing:
            names = "; ".join(" ".join(f"{k}={v}" for k, v in zip(plan["key"], r)) for r in missing[:5])
            sys.exit(f"merge: {len(missing)} of {len(plan['runs'])} runs missing ({names}{' ...' if len(missing) > 5 else ''})")
        order = {tuple(r): i for i, r in enumerate(plan["runs"])}
        rows.sort(key=lambda row: order.get(tuple(row[k] for k in plan["key"]), len(order)))
    w = csv.DictWriter(sys.stdout, fieldnames=header, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    print(f"merge: {len(rows)} rows from {len(a.csvs)} files" + (", every run of the plan present" if plan else ""),
          file=sys.stderr)


if __name__ == "__main__":
    main()
