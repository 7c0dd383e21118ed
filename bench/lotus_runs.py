"""Runs many `lotus run` jobs a few at a time, resumably (shared by run_grid.py and learning_curve.py).

A job is a tuple whose first element is its suite. Finished jobs (results.json in their folder) are
skipped, interrupted ones (state.json, no results.json) continue with --resume. Runs of one suite share
its datasets: while no job of a suite has finished its datagen, only one run of that suite starts.
"""
import json
import os
import shutil
import subprocess
import time


def keep_small_files(src, dst):
    """Copies a finished run's small files (config, results, run info, plan, every stage's training and
    discovery reports; no datasets, checkpoints or recordings) from `src` to `dst`, to be committed."""
    os.makedirs(dst, exist_ok=True)
    for f in ["config.json", "results.json", "run_info.json", "plan.json"]:
        shutil.copy(os.path.join(src, f), os.path.join(dst, f))
    for stage in sorted(os.listdir(src)):
        for f in ["training.json", "discovery.json"]:
            path = os.path.join(src, stage, f)
            if stage.startswith("stage_") and os.path.exists(path):
                os.makedirs(os.path.join(dst, stage), exist_ok=True)
                shutil.copy(path, os.path.join(dst, stage, f))


def finished(run_dir):
    return os.path.exists(os.path.join(run_dir, "results.json"))


def run_jobs(jobs, run_dir, command, parallel, name, label=lambda job: " ".join(map(str, job))):
    """run_dir(job) -> folder; command(job, resume) -> argv; label(job) names it in progress lines.
    Returns the jobs that failed."""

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

    pending = [j for j in jobs if not finished(run_dir(j))]
    print(f"{name}: {len(jobs)} runs, {len(jobs) - len(pending)} finished, {len(pending)} to go, "
          f"{parallel} at a time", flush=True)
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
                print(f"  {label(job)}: {status} after {time.time() - t0:.0f} s", flush=True)
        while pending and len(running) < parallel:
            busy_suites = {j[0] for j in running}
            ready = [j for j in pending if j[0] not in busy_suites or datasets_ready(j[0])]
            if not ready:
                break
            job = ready[0]
            pending.remove(job)
            d = run_dir(job)
            os.makedirs(d, exist_ok=True)
            resume = os.path.exists(os.path.join(d, "state.json"))
            cmd = command(job, resume)
            log = open(os.path.join(d, "run.log"), "a")
            log.write("$ " + " ".join(cmd) + "\n")
            log.flush()
            running[job] = (subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT), log, time.time())
            print(f"  {label(job)}: {'resumed' if resume else 'started'}", flush=True)
        time.sleep(2)
    return failed
