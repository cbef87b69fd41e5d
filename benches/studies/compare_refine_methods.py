#!/usr/bin/env python3
"""Refined fitting factors of two scans of the same injections, injection by injection.

Used for the relative-binning refinement against the exact one (every evaluation a full-grid
overlap with the exact peak): run the same bank and injections twice,

    fitfactor scan BANK INJ --out A --refine --refine-method relative-binning ...
    fitfactor scan BANK INJ --out B --refine --refine-method exact ...

then `compare_refine_methods.py A/results.csv B/results.csv [--tolerance 1e-5]`. Prints how many
refined FFs agree within the tolerance, how many are higher or lower in A, the largest
differences, and the injections outside the tolerance. Standard library only.
"""
import argparse
import csv
import sys


def read(path):
    with open(path, newline="") as f:
        rows = {}
        for r in csv.DictReader(f):
            if r["status"] != "ok" or not r["fitting_factor_refined"]:
                continue
            rows[int(r["injection_index"])] = r
        return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a", help="results.csv of the first scan (e.g. relative binning)")
    ap.add_argument("b", help="results.csv of the second scan (e.g. exact)")
    ap.add_argument("--tolerance", type=float, default=1e-5)
    ap.add_argument("--list", type=int, default=20, help="list at most this many injections outside the tolerance")
    args = ap.parse_args()
    a, b = read(args.a), read(args.b)
    common = sorted(set(a) & set(b))
    if not common:
        sys.exit("no injection refined in both files")
    if set(a) != set(b):
        print(f"refined in one file only: {len(set(a) ^ set(b))} injections (left out)")
    d = [(float(a[i]["fitting_factor_refined"]) - float(b[i]["fitting_factor_refined"]), i) for i in common]
    within = [x for x in d if abs(x[0]) <= args.tolerance]
    higher = sorted([x for x in d if x[0] > args.tolerance], reverse=True)
    lower = sorted([x for x in d if x[0] < -args.tolerance])
    print(f"{len(common)} injections refined in both; |FF_a - FF_b| <= {args.tolerance:g}: {len(within)}")
    print(f"a higher: {len(higher)} (largest {higher[0][0]:+.3e})" if higher else "a higher: 0")
    print(f"a lower:  {len(lower)} (largest {lower[0][0]:+.3e})" if lower else "a lower:  0")
    print(f"max |FF_a - FF_b| = {max(abs(x[0]) for x in d):.3e}")
    out = sorted(higher + lower, key=lambda x: -abs(x[0]))[: args.list]
    if out:
        print("injection  mass1  mass2  e0     FF_a        FF_b        a - b")
        for diff, i in out:
            r = a[i]
            print(f"{i:9d}  {float(r['mass1']):5.2f}  {float(r['mass2']):5.2f}  {float(r['eccentricity']):4.2f}  "
                  f"{float(r['fitting_factor_refined']):.8f}  {float(b[i]['fitting_factor_refined']):.8f}  {diff:+.3e}")


if __name__ == "__main__":
    main()
