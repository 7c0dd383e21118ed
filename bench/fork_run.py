#!/usr/bin/env python3
"""Branches a run at stage C: a new run folder that reuses the source run's stages 0..C-1 (their
datasets, skill libraries, policies and evaluations) and runs stages C.. with other settings.

For experiments on lifelong stages (e.g. the fine-tuning rate from stage 1 on) without training the
base stage again. The source run's command line (run_info.json) is run again into the new folder with
--resume and the extra --set values; its config.json is the source's with those keys changed, so
`lotus run` still refuses anything else that differs. Only settings that stages before C do not
read may be changed (train.finetune_lr, lifelong.num_tasks, ...): the script cannot check that, so it
is the caller's word, written to <out>/fork.json beside the source and the stage. A branch of a
branch runs with its source's --set values too (fork.json's all_sets: the whole lineage's). Not part
of the tests.

  bench/fork_run.py runs/grid2/tabletop-goal/er/seed1 runs/forks/ft1e-4 --stage 1 \\
      --set train.finetune_lr=0.0001 --set lifelong.num_tasks=7

--stage 0 --keep-skills branches inside the base stage: its discovery and skill policies are kept
(their done.json makes the resumed run load them) and its meta-controller, evaluation and everything
after are run again, for settings that only the meta-controller reads (train.meta_epochs, ...).
"""
import argparse
import json
import os
import shutil
import subprocess
import sys


def parse_value(text):
    try:
        return json.loads(text)
    except ValueError:
        return text


def set_key(cfg, dotted, value):
    node = cfg
    keys = dotted.split(".")
    for k in keys[:-1]:
        if k not in node or not isinstance(node[k], dict):
            sys.exit(f"fork_run: config.json has no section '{k}' (key {dotted})")
        node = node[k]
    if keys[-1] not in node:
        # A key of a newer build than the source run's (its section exists): added, so that the
        # resumed run's resolved configuration matches; lotus run still refuses unknown keys.
        print(f"fork_run: {dotted} is new to the source's config.json; added", file=sys.stderr)
    node[keys[-1]] = value


def lineage_of(folder):
    """The --set values of a branch's whole lineage: fork.json's all_sets, or, for a branch made before
    all_sets existed, its sets after those of the folder it came from (fork.json's "from"), recursively."""
    path = os.path.join(folder, "fork.json")
    if not os.path.exists(path):
        return []
    fork = json.load(open(path))
    if "all_sets" in fork:
        return list(fork["all_sets"])
    parent = fork.get("from", "")
    if parent and not os.path.exists(parent):
        sys.exit(f"fork_run: {path} comes from {parent}, which is gone; its --set values cannot be recovered")
    return (lineage_of(parent) if parent else []) + list(fork.get("sets", []))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("source", help="run folder to branch from")
    p.add_argument("out", help="new run folder (must not exist)")
    p.add_argument("--stage", type=int, required=True, help="first stage run again (1 or more; 0 with --keep-skills)")
    p.add_argument("--keep-skills", action="store_true",
                   help="with --stage 0: keep the base stage's discovery and skill policies, train its meta-controller again")
    p.add_argument("--set", action="append", default=[], help="key=value for stages --stage.. (repeatable)")
    p.add_argument("--lotus", default="", help="binary (default: the source run's)")
    p.add_argument("--dry-run", action="store_true", help="prepare the folder, print the command, run nothing")
    a = p.parse_args()
    if a.keep_skills and a.stage != 0:
        sys.exit("fork_run: --keep-skills goes with --stage 0")
    if a.stage < 1 and not a.keep_skills:
        sys.exit("fork_run: --stage must be 1 or more (stage 0 is the whole run; --stage 0 --keep-skills keeps its skills)")
    if os.path.exists(a.out):
        sys.exit(f"fork_run: {a.out} exists; choose a new folder")
    info = json.load(open(os.path.join(a.source, "run_info.json")))
    cfg = json.load(open(os.path.join(a.source, "config.json")))
    state = json.load(open(os.path.join(a.source, "state.json")))
    for c in range(max(a.stage, 1)):
        if f"stage{c}/train" not in state["units"]:
            sys.exit(f"fork_run: {a.source} has not finished stage {c}")
    for s in a.set:
        if "=" not in s:
            sys.exit(f"fork_run: --set {s}: expected key=value")
        k, v = s.split("=", 1)
        set_key(cfg, k, parse_value(v))

    tmp = a.out + ".fork-tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)
    for c in range(a.stage):
        shutil.copytree(os.path.join(a.source, f"stage_{c}"), os.path.join(tmp, f"stage_{c}"))
    keep = {k: v for k, v in state["units"].items()
            if not k.startswith("stage") or int(k[5:].split("/")[0]) < a.stage}
    if a.keep_skills:
        # Stage 0's discovery and trained skills stay; its meta-controller, evaluation and replay go.
        base = os.path.join(a.source, "stage_0")
        dst = os.path.join(tmp, "stage_0")
        os.makedirs(os.path.join(dst, "policy"))
        for f in ("discovery.json", "library.h5"):
            shutil.copy(os.path.join(base, f), os.path.join(dst, f))
        for d in sorted(os.listdir(os.path.join(base, "policy"))):
            if d.startswith("skill_"):
                shutil.copytree(os.path.join(base, "policy", d), os.path.join(dst, "policy", d))
        keep["stage0/discovery"] = state["units"]["stage0/discovery"]
    json.dump({"units": keep}, open(os.path.join(tmp, "state.json"), "w"), indent=1)
    json.dump(cfg, open(os.path.join(tmp, "config.json"), "w"), indent=2)
    shutil.copy(os.path.join(a.source, "run_info.json"), os.path.join(tmp, "run_info.json"))
    # A branch of a branch: the source's own --set values (its whole lineage's) go on the command
    # line first, since run_info.json holds the first sitting's command of the original run.
    lineage = lineage_of(a.source)
    json.dump({"from": os.path.abspath(a.source), "stage": a.stage, "sets": a.set, "all_sets": lineage + a.set},
              open(os.path.join(tmp, "fork.json"), "w"), indent=1)
    os.replace(tmp, a.out)

    cmd = list(info["command_line"])
    if a.lotus:
        cmd[0] = a.lotus
    i = cmd.index("--out")
    cmd[i + 1] = a.out
    cmd = [x for x in cmd if x != "--resume"]
    for s in lineage + a.set:
        cmd += ["--set", s]
    cmd.append("--resume")
    print("$ " + " ".join(cmd), flush=True)
    if a.dry_run:
        return
    with open(os.path.join(a.out, "run.log"), "a") as log:
        log.write("$ " + " ".join(cmd) + "\n")
        log.flush()
        sys.exit(subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT).returncode)


if __name__ == "__main__":
    main()
