#!/usr/bin/env python3
"""Evaluates a policy served by `lotus serve` in LIBERO's simulator with LIBERO's protocol, and writes
the file `lotus eval-import` reads.

    lotus serve RUN --stage C --port 8765 &
    python3 scripts/libero_eval.py --url ws://127.0.0.1:8765 --suite libero_goal --out rates.json
    lotus eval-import RUN --stage C rates.json

Protocol (libero/lifelong/metric.py::evaluate_one_task_success): per task the fixed initial states
0..episodes-1 (20), 20 environments stepped together, 5 all-zero actions for the objects to settle,
then up to 600 policy steps; an episode succeeds if the environment reports done at any step.
Every task the served stage has learned is evaluated (the server's metadata lists them), matched to
LIBERO's task by its name (the dataset file name without _demo.hdf5).

NOT RUN HERE: LIBERO (and robosuite) cannot be installed on the machines lotus is built on. The
lines marked "LIBERO API" follow LIBERO's documented API (its README's getting-started example and
libero/lifelong/metric.py) without having been run; the rest (the client, the observation layout,
the output file) is tested in tests/serve/.
"""

import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from lotus_client import LotusClient  # noqa: E402


def quat2axisangle(q):
    """robosuite's transform_utils.quat2axisangle for (x, y, z, w) quaternions: the ee_ori LIBERO stores."""
    q = np.asarray(q, dtype=np.float64)
    w = np.clip(q[3], -1.0, 1.0)
    den = np.sqrt(1.0 - w * w)
    if np.isclose(den, 0.0):
        return np.zeros(3)
    return q[:3] * 2.0 * np.arccos(w) / den


def observation(raw, keys):
    """One LIBERO env observation as the keys the server asks for (the dataset's obs keys). Images
    stay as the env returns them (OpenGL row order, as the datasets store them: no flip)."""
    ee_pos = np.asarray(raw["robot0_eef_pos"], dtype=np.float64)
    ee_ori = quat2axisangle(raw["robot0_eef_quat"])
    table = {
        "agentview_rgb": lambda: np.asarray(raw["agentview_image"], dtype=np.uint8),
        "eye_in_hand_rgb": lambda: np.asarray(raw["robot0_eye_in_hand_image"], dtype=np.uint8),
        "joint_states": lambda: np.asarray(raw["robot0_joint_pos"], dtype=np.float64),
        "gripper_states": lambda: np.asarray(raw["robot0_gripper_qpos"], dtype=np.float64),
        "ee_pos": lambda: ee_pos,
        "ee_ori": lambda: ee_ori,
        "ee_states": lambda: np.concatenate([ee_pos, ee_ori]),
    }
    missing = [k for k in keys if k not in table]
    if missing:
        raise SystemExit(f"libero_eval: the policy reads {missing}, which LIBERO's environment does not give")
    return {k: table[k]() for k in keys}


def evaluate_task(client, keys, suite, task_id, name, episodes, max_steps, envs):
    # LIBERO API (not run here): the task's BDDL file, fixed initial states and vectorised envs.
    from libero.libero import get_libero_path
    from libero.libero.envs import OffScreenRenderEnv, SubprocVectorEnv

    task = suite.get_task(task_id)
    bddl = os.path.join(get_libero_path("bddl_files"), task.problem_folder, task.bddl_file)
    init_states = suite.get_task_init_states(task_id)
    env_args = {"bddl_file_name": bddl, "camera_heights": 128, "camera_widths": 128}
    successes = []
    for first in range(0, episodes, envs):
        n = min(envs, episodes - first)
        env = SubprocVectorEnv([lambda: OffScreenRenderEnv(**env_args) for _ in range(n)])  # LIBERO API
        env.reset()
        env.seed(0)
        raw = env.set_init_state(init_states[first : first + n])  # LIBERO API
        for _ in range(5):  # objects settle, as LIBERO's evaluation does
            raw, _, _, _ = env.step(np.zeros((n, 7)))
        sessions = [client.start(name) for _ in range(n)]
        done = np.zeros(n, dtype=bool)
        for _ in range(max_steps):
            outs = client.step_many([(s, observation(raw[i], keys)) for i, s in enumerate(sessions)])
            actions = np.stack([o["action"] for o in outs])
            raw, _, dones, _ = env.step(actions)  # LIBERO API: done = the task's goal holds
            done |= np.asarray(dones, dtype=bool)
            if done.all():
                break
        for s in sessions:
            s.close()
        env.close()
        successes.extend(bool(d) for d in done)
        print(f"  {name}: {sum(successes)}/{len(successes)} so far", flush=True)
    return successes


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--url", default="ws://127.0.0.1:8765")
    p.add_argument("--suite", required=True, help="LIBERO benchmark: libero_goal, libero_object, libero_90, ...")
    p.add_argument("--out", required=True, help="the rates file for lotus eval-import")
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--max-steps", type=int, default=600)
    p.add_argument("--envs", type=int, default=20, help="environments stepped together")
    a = p.parse_args()

    from libero.libero import benchmark  # LIBERO API (not run here)

    suite = benchmark.get_benchmark_dict()[a.suite]()  # LIBERO API
    libero_names = [suite.get_task(i).name for i in range(suite.n_tasks)]  # LIBERO API
    with LotusClient(a.url, timeout=600) as client:
        meta = client.metadata()
        keys = list(meta["observation"])
        rates = {}
        for t in meta["tasks"]:
            if t["name"] not in libero_names:
                raise SystemExit(f"libero_eval: task {t['name']} is not a task of {a.suite}")
            print(f"{t['name']} ({t['language']})", flush=True)
            succ = evaluate_task(client, keys, suite, libero_names.index(t["name"]), t["name"], a.episodes,
                                 a.max_steps, a.envs)
            rates[t["name"]] = {"successes": succ}
    out = {"stage": meta["stage"], "tasks": rates}
    tmp = a.out + ".tmp"
    with open(tmp, "w") as f:
        json.dump(out, f, indent=1)
    os.replace(tmp, a.out)
    print(f"wrote {a.out}: stage {meta['stage']}, {len(rates)} tasks")


if __name__ == "__main__":
    main()
