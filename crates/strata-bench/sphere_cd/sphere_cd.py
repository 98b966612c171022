#!/usr/bin/env python3
"""Drag of the laminar sphere at Re = 100 on strata meshes, with and without a wake region.

A diameter-1 geodesic sphere (icosahedron subdivided LEVEL times, points on the sphere), 14
layers of h0 = 0.002 (growth 1.2), a box farfield of half-size 20, meshed by `strata mesh`
to an OpenFOAM polyMesh; simpleFoam (laminar, steady, nu = 0.01, U = 1: Re = 100) with the
case template beside this script; Cd from the forceCoeffs function object, averaged over the
last AVERAGE iterations, against Cd = 1.087 (Clift, Grace & Weber, "Bubbles, Drops, and
Particles", 1978, the standard drag curve at Re = 100).

Usage: sphere_cd.py [--strata BIN] [--work DIR] [--iterations N] [--level L]
                    [--wake AXIS,LENGTH,HALF_ANGLE] [--wake-size H] [--only base|wake]
Defaults: level 3 (1,280 triangles), 1,000 iterations, wake +x,3,5 with edge 0.12.
Needs OpenFOAM (Debian package `openfoam`, sourced from /usr/share/openfoam/etc/bashrc).
Prints a Markdown table: case, cells, Cd, error.
"""
import argparse
import json
import math
import os
import shutil
import struct
import subprocess
import sys

CD_REF = 1.087
AVERAGE = 50
HERE = os.path.dirname(os.path.abspath(__file__))
FOAM_RC = "/usr/share/openfoam/etc/bashrc"


def icosphere(level, radius):
    t = (1.0 + 5 ** 0.5) / 2.0
    pts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
           (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    pts = [tuple(c / math.sqrt(sum(x * x for x in p)) for c in p) for p in pts]
    tris = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
            (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
            (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(level):
        mid = {}

        def m(a, b):
            k = (min(a, b), max(a, b))
            if k not in mid:
                p = [(pts[a][i] + pts[b][i]) / 2 for i in range(3)]
                n = math.sqrt(sum(x * x for x in p))
                pts.append(tuple(x / n for x in p))
                mid[k] = len(pts) - 1
            return mid[k]

        new = []
        for a, b, c in tris:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        tris = new
    return [tuple(radius * x for x in p) for p in pts], tris


def write_stl(path, pts, tris):
    with open(path, "wb") as f:
        f.write(b"solid wall".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for a, b, c in tris:
            f.write(struct.pack("<3f", 0, 0, 0))
            for v in (a, b, c):
                f.write(struct.pack("<3f", *pts[v]))
            f.write(b"\0\0")


def foam(cmd, case, log):
    full = f"source {FOAM_RC} >/dev/null 2>&1; {cmd} -case {case} > {log} 2>&1"
    return subprocess.run(["bash", "-c", full]).returncode


def patch_names(case):
    """(wall patch, farfield patch) from the polyMesh boundary file."""
    text = open(os.path.join(case, "constant", "polyMesh", "boundary")).read()
    names, wall, far = [], None, None
    import re
    for name, body in re.findall(r"\n\s*(\w+)\s*\{([^}]*)\}", text):
        names.append(name)
        if re.search(r"type\s+wall\s*;", body):
            wall = name
        elif "farfield" in name.lower():
            far = name
    return wall, far, names


def last_cd(case):
    """Mean Cd over the last AVERAGE iterations of the forceCoeffs output."""
    root = os.path.join(case, "postProcessing", "forceCoeffs")
    for dirpath, _, files in os.walk(root):
        for fn in files:
            if fn.startswith(("coefficient", "forceCoeffs")) and fn.endswith(".dat"):
                path = os.path.join(dirpath, fn)
                header, rows = None, []
                for line in open(path):
                    if line.startswith("#"):
                        cols = line[1:].split()
                        if "Cd" in cols:
                            header = cols
                        continue
                    if line.strip():
                        rows.append(line.split())
                if header and rows:
                    k = header.index("Cd")
                    tail = [float(r[k]) for r in rows[-AVERAGE:]]
                    return sum(tail) / len(tail), len(rows)
    return None, 0


def run_case(args, name, extra):
    work = os.path.join(args.work, name)
    shutil.rmtree(work, ignore_errors=True)
    shutil.copytree(os.path.join(HERE, "case"), work)
    stl = os.path.join(args.work, "sphere.stl")
    report = os.path.join(work, "report.json")
    cmd = [args.strata, "mesh", stl, "-o", os.path.join(work, "constant", "polyMesh"),
           "--first-height", "0.002", "--layers", "14", "--growth", "1.2", "--farfield", "box:19.5",
           "--quiet", "--report", report] + extra
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        return {"case": name, "error": r.stderr.strip()[:300]}
    cells = sum(json.load(open(report))["cells"].values())
    wall, far, names = patch_names(work)
    if wall is None or far is None:
        return {"case": name, "error": f"patches {names}: no wall or farfield"}
    for rel in ("0/U", "0/p", "system/controlDict"):
        p = os.path.join(work, rel)
        s = open(p).read().replace("WALL_PATCH", wall).replace("FARFIELD_PATCH", far)
        s = s.replace("ITERATIONS", str(args.iterations))
        open(p, "w").write(s)
    rc = foam("simpleFoam", work, os.path.join(work, "simpleFoam.log"))
    cd, n = last_cd(work)
    if cd is None:
        return {"case": name, "cells": cells, "error": f"simpleFoam exit {rc}, no forceCoeffs output"}
    return {"case": name, "cells": cells, "cd": cd, "iterations": n, "error_pct": 100 * (cd - CD_REF) / CD_REF,
            "extra": " ".join(extra)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--strata", default=os.path.join(HERE, "..", "..", "..", "target", "release", "strata"))
    ap.add_argument("--work", default="/tmp/strata-sphere-cd")
    ap.add_argument("--iterations", type=int, default=1000)
    ap.add_argument("--level", type=int, default=3)
    ap.add_argument("--wake", default="+x,3,5")
    ap.add_argument("--wake-size", default="0.12")
    ap.add_argument("--only", choices=["base", "wake"])
    args = ap.parse_args()
    if not os.path.exists(FOAM_RC):
        print(f"SKIPPED: OpenFOAM not found ({FOAM_RC})")
        return 0
    os.makedirs(args.work, exist_ok=True)
    pts, tris = icosphere(args.level, 0.5)
    write_stl(os.path.join(args.work, "sphere.stl"), pts, tris)
    cases = [("base", []), ("wake", ["--wake", args.wake, "--wake-size", args.wake_size])]
    rows = [run_case(args, n, e) for n, e in cases if args.only in (None, n)]
    print(f"| case | flags | cells | Cd (mean of last {AVERAGE}) | error vs {CD_REF} | iterations |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        if "error" in r:
            print(f"| {r['case']} | | {r.get('cells', '')} | FAILED: {r['error']} | | |")
        else:
            print(f"| {r['case']} | {r['extra'] or '-'} | {r['cells']} | {r['cd']:.4f} | {r['error_pct']:+.2f} % | {r['iterations']} |")
    return 0 if all("error" not in r for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
