#!/usr/bin/env python3
"""The comparison grid (suites x algorithms x seeds) for this project's result pages: a thin caller of
`lotus grid` (the product's command, see the README), which runs every cell with `lotus run --resume`
into <out>/<suite>/<algo>/seed<n> and writes the comparison. This script adds --keep: copy the small
files of every finished run (config, results, run info, training reports) under a folder to commit.
Safe to stop and start again: finished runs are skipped, interrupted ones continue. Not part of the tests.

  bench/run_grid.py                                   # cpu preset, both suites, all algorithms, seeds 1-3
  bench/run_grid.py --suites tabletop-goal --algos lotus,er --seeds 1 --parallel 2 --out runs/grid
  bench/run_grid.py --summary-only --keep docs/results/grid   # the table, and the small files to commit

Each run gets --threads <cores / parallel> (or --threads N). The datasets folder is passed as
data.dir=<out>/datasets as given (relative when --out is), as the grids made before `lotus grid` had it,
so that those grids' runs resume.
"""
import argparse
import json
import os
import subprocess
import sys

import lotus_runs


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--preset", default="cpu")
    p.add_argument("--suites", default="tabletop-goal,tabletop-object")
    p.add_argument("--algos", default="", help="comma-separated (default: every algorithm lotus has)")
    p.add_argument("--seeds", default="1,2,3")
    p.add_argument("--parallel", type=int, default=2)
    p.add_argument("--threads", type=int, default=0, help="LibTorch threads per run (default: cores / parallel)")
    p.add_argument("--out", default=os.path.join(root, "runs", "grid"))
    p.add_argument("--lotus", default=os.path.join(root, "build", "apps", "lotus"))
    p.add_argument("--set", action="append", default=[], help="extra --set for every run")
    p.add_argument("--keep", default="", help="copy the small files of every finished run under this folder "
                   "(<keep>/<suite>/<algo>/seed<n>/: config, results, run info, training reports), to be committed")
    p.add_argument("--summary-only", action="store_true", help="run nothing: compare (and --keep) what has finished")
    a = p.parse_args()
    if not os.access(a.lotus, os.X_OK):
        sys.exit(f"run_grid: {a.lotus} is not an executable; build first (make build)")
    threads = a.threads if a.threads > 0 else max(1, (os.cpu_count() or 2) // a.parallel)
    rc = 0
    if a.summary_only:
        rc = subprocess.run([a.lotus, "grid", "--compare", "--out", a.out]).returncode
    else:
        cmd = [a.lotus, "grid", "--out", a.out, "--preset", a.preset, "--suites", a.suites, "--seeds", a.seeds,
               "--parallel", str(a.parallel), "--threads", str(threads),
               "--set", "data.dir=" + os.path.join(a.out, "datasets")]
        if a.algos:
            cmd += ["--algos", a.algos]
        for s in a.set:
            cmd += ["--set", s]
        rc = subprocess.run(cmd).returncode
    if a.keep:
        grid = json.load(open(os.path.join(a.out, "grid.json")))
        for c in grid["cells"]:
            d = os.path.join(a.out, c["suite"], c["algo"], f"seed{c['seed']}")
            if lotus_runs.finished(d):
                lotus_runs.keep_small_files(d, os.path.join(a.keep, os.path.relpath(d, a.out)))
    sys.exit(rc)


if __name__ == "__main__":
    main()
