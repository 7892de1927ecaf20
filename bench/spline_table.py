#!/usr/bin/env python3
"""Spline segments vs polyline vertices, and the time the splines add (bench/README.md, issue 14).

For every case in tests/cases (or the given ones) and the tolerance series (sphere-band-vs-tilted-plane
at 1e-3 .. 1e-10): `zonotrace intersect CASE` with and without --splines, best of --reps runs of
stats.seconds each (the engine's own clock, without process start), and the segment counts.
Usage: bench/spline_table.py [--cli build/zonotrace] [--reps 5] [CASE.json ...]
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(cli, case, tol, splines):
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        cmd = [cli, "intersect", case, "-o", out.name] + (["--tolerance", repr(tol)] if tol else [])
        if splines:
            cmd.append("--splines")
        subprocess.run(cmd, check=True)
        with open(out.name) as f:
            return json.load(f)


def row(cli, case, tol, reps):
    best_on = best_off = float("inf")
    r_on = None
    for _ in range(reps):
        r_on = run(cli, case, tol, True)
        best_on = min(best_on, r_on["stats"]["seconds"])
        best_off = min(best_off, run(cli, case, tol, False)["stats"]["seconds"])
    curves = r_on["curves"]
    vertices = sum(len(c["points"]) for c in curves)
    segments = sum(len(c["spline"]["tau"]) - 1 for c in curves if "spline" in c)
    failed = sum(1 for c in curves if "spline" not in c)
    spline_s = r_on["stats"].get("spline_seconds", 0.0)
    bound = max((c["spline"]["bound"] for c in curves if "spline" in c), default=0.0)
    name = os.path.basename(case)[:-5] + (f" @ {tol:g}" if tol else "")
    ratio = f"{vertices / segments:.0f}" if segments else "–"
    extra = f"{100 * (best_on - best_off) / best_off:+.0f} %" if best_off > 0 else "–"
    return (f"| {name} | {len(curves)} | {failed} | {vertices} | {segments} | {ratio} | {bound:.2g} | "
            f"{1000 * best_off:.2f} | {1000 * best_on:.2f} | {1000 * spline_s:.2f} | {extra} |")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", default=os.path.join(ROOT, "build", "zonotrace"))
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("cases", nargs="*")
    a = ap.parse_args()
    cases = a.cases or sorted(glob.glob(os.path.join(ROOT, "tests", "cases", "*.json")))
    print("| case | curves | no spline | vertices | segments | vertices / segment | max bound | ms without | "
          "ms with | ms splines | added |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for c in cases:
        print(row(a.cli, c, None, a.reps), flush=True)
    if not a.cases:
        band = os.path.join(ROOT, "tests", "cases", "sphere-band-vs-tilted-plane.json")
        for e in range(3, 11):
            print(row(a.cli, band, 10.0 ** -e, a.reps), flush=True)


if __name__ == "__main__":
    sys.exit(main())
