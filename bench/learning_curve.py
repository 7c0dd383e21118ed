#!/usr/bin/env python3
"""Learning curves and training experiments on a suite's base stage (or its first stages).

Runs `lotus run` for every (suite, algo, epochs, seed) of the grid below, a few at a time, each run's
epoch budget given to every network it trains (skills, meta-controller, flat policy) with every
training window once per epoch (train.windows_per_epoch=0), then prints the success of every learned
task after the last stage run, the mean per run and the mean +- s.e. over seeds. Safe to stop and
start again at any time: finished runs are skipped, interrupted ones continue with --resume, so a
curve can be completed over several sittings. Not part of the tests.

  bench/learning_curve.py                                      # both suites, er + lotus, 5..100 epochs, seeds 1-2
  bench/learning_curve.py --suites tabletop-goal --algos er --epochs 50 --seeds 1 \\
      --tag onehot --set policy.language.normalize=false       # one experiment: its own folder under --out
  bench/learning_curve.py --summary-only --tag base            # the table of what has finished
  bench/learning_curve.py --json curves.json                   # the table as JSON too
  bench/learning_curve.py --summary-only --tag base --keep docs/results/learning
                          # copies each finished run's small files (config, results, run info, training
                          # reports) to docs/results/learning/<tag>/..., to be committed

By default only the base stage runs (the first 6 tasks, the cpu preset's base stage); --tasks N keeps the
first N tasks of the suite instead (e.g. 7: base + stage 1). Datasets go to <out>/datasets and are shared.
"""
import argparse
import json
import math
import os
import sys

import lotus_runs


def mean_se(xs):
    if not xs:
        return float("nan"), float("nan")
    m = sum(xs) / len(xs)
    if len(xs) < 2:
        return m, float("nan")
    var = sum((x - m) ** 2 for x in xs) / (len(xs) - 1)
    return m, math.sqrt(var / len(xs))


def last_row(results):
    """The success of every task learned so far after the last stage that ran."""
    rows = [r for r in results["success_matrix"] if any(v is not None for v in r)]
    row = rows[-1]
    return [v for v in row if v is not None]


def selected_unit(run):
    """The base stage's rollout-selected unit (flat policy or meta-controller) of a finished run, or None."""
    path = os.path.join(run, "stage_0", "training.json")
    if not os.path.exists(path):
        return None
    for u in json.load(open(path))["units"]:
        if u.get("selection") == "rollout":
            return u
    return None


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--preset", default="cpu")
    p.add_argument("--suites", default="tabletop-goal,tabletop-object")
    p.add_argument("--algos", default="er,lotus")
    p.add_argument("--epochs", default="5,10,25,50,100")
    p.add_argument("--seeds", default="1,2")
    p.add_argument("--tasks", type=int, default=6, help="first N tasks of the suite (default 6: the cpu preset's base stage)")
    p.add_argument("--tag", default="base", help="experiment name: runs go to <out>/<tag>/...")
    p.add_argument("--parallel", type=int, default=2)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--out", default=os.path.join(root, "runs", "curves"))
    p.add_argument("--lotus", default=os.path.join(root, "build", "apps", "lotus"))
    p.add_argument("--set", action="append", default=[], help="extra --set for every run of this tag")
    p.add_argument("--summary-only", action="store_true")
    p.add_argument("--json", default="", help="also write the summary to this JSON file")
    p.add_argument("--keep", default="", help="copy the small files of every finished run under this folder")
    a = p.parse_args()
    if not a.summary_only and not os.access(a.lotus, os.X_OK):
        sys.exit(f"learning_curve: {a.lotus} is not an executable; build first (make build)")

    jobs = [(s, al, int(e), int(seed)) for s in a.suites.split(",") for al in a.algos.split(",")
            for e in a.epochs.split(",") for seed in a.seeds.split(",")]
    data_dir = os.path.join(a.out, "datasets")

    def run_dir(job):
        s, al, e, seed = job
        return os.path.join(a.out, a.tag, s, al, f"e{e}", f"seed{seed}")

    def finished(job):
        return lotus_runs.finished(run_dir(job))

    def command(job, resume):
        s, al, e, seed = job
        cmd = [a.lotus, "run", "--preset", a.preset, "--suite", s, "--algo", al, "--seed", str(seed),
               "--out", run_dir(job), "--threads", str(a.threads), "--quiet",
               "--set", f"data.dir={data_dir}", "--set", "train.windows_per_epoch=0",
               "--set", f"train.skill_epochs={e}", "--set", f"train.meta_epochs={e}", "--set", f"train.flat_epochs={e}",
               "--set", f"lifelong.num_tasks={a.tasks}"]
        for x in a.set:
            cmd += ["--set", x]
        if resume:
            cmd.append("--resume")
        return cmd

    if not a.summary_only:
        failed = lotus_runs.run_jobs(jobs, run_dir, command, a.parallel, f"learning_curve[{a.tag}]")
        if failed:
            print(f"learning_curve: {len(failed)} run(s) failed", file=sys.stderr)

    summary = []
    print(f"\n{a.tag}: success per learned task after the last stage (percent), mean per run; then mean +- s.e. over seeds")
    for s in a.suites.split(","):
        for al in a.algos.split(","):
            for e in a.epochs.split(","):
                means, per = [], []
                for seed in a.seeds.split(","):
                    job = (s, al, int(e), int(seed))
                    if not finished(job):
                        continue
                    r = json.load(open(os.path.join(run_dir(job), "results.json")))
                    row = last_row(r)
                    per.append((int(seed), row))
                    means.append(100 * sum(row) / len(row))
                if not per:
                    continue
                m, se = mean_se(means)
                for seed, row in per:
                    print(f"  {s:16s} {al:10s} e{e:>4s} seed {seed}: " + " ".join(f"{100 * v:3.0f}" for v in row) +
                          f"  mean {100 * sum(row) / len(row):5.1f}")
                print(f"  {s:16s} {al:10s} e{e:>4s} mean over {len(means)} seed(s): {m:5.1f} +- {se:.1f}")
                entry = {"tag": a.tag, "suite": s, "algo": al, "epochs": int(e),
                         "seeds": [sd for sd, _ in per], "success": [row for _, row in per],
                         "mean": m, "se": se}
                # train.selection=rollout: the selection rollouts' success (held-out initial states) at
                # every selection point of the base stage's flat policy or meta-controller.
                curves, kept = {}, {}
                for seed, _ in per:
                    u = selected_unit(run_dir((s, al, int(e), seed)))
                    if u:
                        curves[seed] = {p["epoch"]: p["success"] for p in u["curve"]}
                        kept[seed] = u["best_epoch"]
                if curves:
                    epochs = sorted({ep for c in curves.values() for ep in c})
                    print(f"  {s:16s} {al:10s} e{e:>4s} selection rollouts (mean over seeds, %) by epoch: " +
                          " ".join(f"{ep}:{100 * mean_se([c[ep] for c in curves.values() if ep in c])[0]:.0f}"
                                   for ep in epochs))
                    for seed, c in curves.items():
                        print(f"    seed {seed}: selected epoch {kept[seed]}; " +
                              " ".join(f"{ep}:{100 * v:.0f}" for ep, v in sorted(c.items())))
                    entry["selection_curves"] = {str(k): {str(ep): v for ep, v in c.items()} for k, c in curves.items()}
                summary.append(entry)
    if a.keep:
        for job in jobs:
            if not finished(job):
                continue
            src = run_dir(job)
            lotus_runs.keep_small_files(src, os.path.join(a.keep, os.path.relpath(src, a.out)))
    if a.json:
        with open(a.json + ".tmp", "w") as f:
            json.dump(summary, f, indent=1)
        os.replace(a.json + ".tmp", a.json)


if __name__ == "__main__":
    main()
