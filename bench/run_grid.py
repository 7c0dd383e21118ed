#!/usr/bin/env python3
"""Runs the comparison grid (suites x algorithms x seeds) with `lotus run`, a few runs at a time,
then `lotus compare` over everything finished. Safe to stop and start again at any time:
finished runs are skipped, interrupted ones continue with --resume, so the grid can be completed
over several sittings. Not part of the tests.

  bench/run_grid.py                                   # cpu preset, both suites, all algorithms, seeds 1-3
  bench/run_grid.py --suites tabletop-goal --algos lotus,er --seeds 1 --parallel 2 --out runs/grid

Each run gets --threads <cores / parallel> (or --threads N). Runs of one suite share its datasets; while no
dataset of a suite exists yet, only one run of that suite starts (it generates them).
"""
import argparse
import json
import os
import subprocess
import sys
import time

ALGOS = ["sequential", "er", "buds", "lotus-ft", "lotus", "lotus-no-new-skills"]


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--preset", default="cpu")
    p.add_argument("--suites", default="tabletop-goal,tabletop-object")
    p.add_argument("--algos", default=",".join(ALGOS))
    p.add_argument("--seeds", default="1,2,3")
    p.add_argument("--parallel", type=int, default=2)
    p.add_argument("--threads", type=int, default=0, help="LibTorch threads per run (default: cores / parallel)")
    p.add_argument("--out", default=os.path.join(root, "runs", "grid"))
    p.add_argument("--lotus", default=os.path.join(root, "build", "apps", "lotus"))
    p.add_argument("--set", action="append", default=[], help="extra --set for every run")
    a = p.parse_args()
    if not os.access(a.lotus, os.X_OK):
        sys.exit(f"run_grid: {a.lotus} is not an executable; build first (make build)")
    threads = a.threads if a.threads > 0 else max(1, (os.cpu_count() or 2) // a.parallel)
    data_dir = os.path.join(a.out, "datasets")
    jobs = [(s, al, int(seed)) for s in a.suites.split(",") for al in a.algos.split(",") for seed in a.seeds.split(",")]

    def run_dir(job):
        s, al, seed = job
        return os.path.join(a.out, s, al, f"seed{seed}")

    def finished(job):
        return os.path.exists(os.path.join(run_dir(job), "results.json"))

    def datasets_ready(suite):
        for j in jobs:
            st = os.path.join(run_dir(j), "state.json")
            if j[0] == suite and os.path.exists(st):
                try:
                    if "datagen" in json.load(open(st))["units"]:
                        return True
                except (ValueError, KeyError):
                    pass
        return False

    pending = [j for j in jobs if not finished(j)]
    print(f"run_grid: {len(jobs)} runs, {len(jobs) - len(pending)} finished, {len(pending)} to go, "
          f"{a.parallel} at a time with {threads} thread(s) each", flush=True)
    running = {}
    failed = []
    while pending or running:
        for job, (proc, log, t0) in list(running.items()):
            if proc.poll() is not None:
                log.close()
                del running[job]
                status = "done" if proc.returncode == 0 else f"FAILED (exit {proc.returncode}, see run.log)"
                if proc.returncode != 0:
                    failed.append(job)
                print(f"  {job[0]} {job[1]} seed {job[2]}: {status} after {time.time() - t0:.0f} s", flush=True)
        while pending and len(running) < a.parallel:
            busy_suites = {j[0] for j in running}
            ready = [j for j in pending if j[0] not in busy_suites or datasets_ready(j[0])]
            if not ready:
                break
            job = ready[0]
            pending.remove(job)
            d = run_dir(job)
            os.makedirs(d, exist_ok=True)
            resume = os.path.exists(os.path.join(d, "state.json"))
            cmd = [a.lotus, "run", "--preset", a.preset, "--suite", job[0], "--algo", job[1], "--seed", str(job[2]),
                   "--out", d, "--threads", str(threads), "--quiet", "--set", f"data.dir={data_dir}"]
            for s in a.set:
                cmd += ["--set", s]
            if resume:
                cmd.append("--resume")
            log = open(os.path.join(d, "run.log"), "a")
            log.write("$ " + " ".join(cmd) + "\n")
            log.flush()
            running[job] = (subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT), log, time.time())
            print(f"  {job[0]} {job[1]} seed {job[2]}: {'resumed' if resume else 'started'}", flush=True)
        time.sleep(2)
    done = [run_dir(j) for j in jobs if finished(j)]
    if done:
        subprocess.run([a.lotus, "compare", *done, "--out", a.out, "--quiet"], check=False)
    if failed:
        sys.exit(f"run_grid: {len(failed)} run(s) failed")


if __name__ == "__main__":
    main()
