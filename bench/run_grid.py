#!/usr/bin/env python3
"""Runs the comparison grid (suites x algorithms x seeds) with `lotus run`, a few runs at a time,
then `lotus compare` over everything finished. Safe to stop and start again at any time:
finished runs are skipped, interrupted ones continue with --resume, so the grid can be completed
over several sittings. Not part of the tests.

  bench/run_grid.py                                   # cpu preset, both suites, all algorithms, seeds 1-3
  bench/run_grid.py --suites tabletop-goal --algos lotus,er --seeds 1 --parallel 2 --out runs/grid
  bench/run_grid.py --summary-only --keep docs/results/grid   # the table, and the small files to commit

Each run gets --threads <cores / parallel> (or --threads N). Runs of one suite share its datasets; while no
dataset of a suite exists yet, only one run of that suite starts (it generates them).
"""
import argparse
import os
import subprocess
import sys

import lotus_runs



def algorithm_names(lotus):
    """The algorithms `lotus` accepts, in the paper's order (lifelong.algo's choices in `lotus config --doc`)."""
    out = subprocess.run([lotus, "config", "--doc"], check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        if line.startswith("lifelong.algo "):
            return [w for w in line.split() if "|" in w][0].split("|")
    sys.exit(f"run_grid: {lotus} config --doc lists no lifelong.algo")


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
    if not a.algos:
        a.algos = ",".join(algorithm_names(a.lotus))
    threads = a.threads if a.threads > 0 else max(1, (os.cpu_count() or 2) // a.parallel)
    data_dir = os.path.join(a.out, "datasets")
    jobs = [(s, al, int(seed)) for s in a.suites.split(",") for al in a.algos.split(",") for seed in a.seeds.split(",")]

    def run_dir(job):
        s, al, seed = job
        return os.path.join(a.out, s, al, f"seed{seed}")

    def command(job, resume):
        cmd = [a.lotus, "run", "--preset", a.preset, "--suite", job[0], "--algo", job[1], "--seed", str(job[2]),
               "--out", run_dir(job), "--threads", str(threads), "--quiet", "--set", f"data.dir={data_dir}"]
        for s in a.set:
            cmd += ["--set", s]
        if resume:
            cmd.append("--resume")
        return cmd

    failed = []
    if not a.summary_only:
        failed = lotus_runs.run_jobs(jobs, run_dir, command, a.parallel, "run_grid",
                                     label=lambda j: f"{j[0]} {j[1]} seed {j[2]}")
    done = [run_dir(j) for j in jobs if lotus_runs.finished(run_dir(j))]
    if done:
        subprocess.run([a.lotus, "compare", *done, "--out", a.out, "--quiet"], check=False)
    if a.keep:
        for d in done:
            lotus_runs.keep_small_files(d, os.path.join(a.keep, os.path.relpath(d, a.out)))
    if failed:
        sys.exit(f"run_grid: {len(failed)} run(s) failed")


if __name__ == "__main__":
    main()
