#!/usr/bin/env python3
"""Replays one demo of a dataset through `lotus serve` with scripts/lotus_client.py and checks the
actions against what the policy gave in process (`lotus serve RUN --replay ... --demo I`, JSON).
Frames go as LIBERO's files hold them (h5py, OpenGL row order), with the keys the metadata lists."""

import argparse
import json
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "scripts"))
from lotus_client import LotusClient, LotusServerError  # noqa: E402


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--url", required=True)
    p.add_argument("--dataset", required=True)
    p.add_argument("--demo", type=int, required=True)
    p.add_argument("--expected", required=True)
    a = p.parse_args()
    expected = json.load(open(a.expected))
    want = np.array(expected["actions"])
    with LotusClient(a.url) as client, h5py.File(a.dataset, "r") as f:
        meta = client.metadata()
        keys = meta["observation"]
        demo = f["data"][f"demo_{a.demo}"]["obs"]
        frames = {k: demo[k][()] for k in keys}
        with client.start(expected["task"]) as session:
            got, skills = [], []
            for t in range(len(want)):
                out = session.step({k: v[t] for k, v in frames.items()})
                got.append(out["action"])
                skills.append(out["skill"])
            # A wrong shape is an error reply naming the key; the session goes on afterwards.
            bad = {k: v[0] for k, v in frames.items()}
            name = next(k for k in keys if keys[k]["dtype"] == "float64")
            bad[name] = np.zeros(99)
            try:
                session.step(bad)
                print("a wrong shape was accepted")
                return 1
            except LotusServerError as e:
                if name not in str(e) or "expected" not in str(e):
                    print(f"unhelpful error: {e}")
                    return 1
            session.step({k: v[0] for k, v in frames.items()})
    got = np.array(got)
    if got.shape != want.shape:
        print(f"shape {got.shape} != {want.shape}")
        return 1
    err = np.abs(got - want).max()
    if err > 1e-6 or skills != expected["skills"]:
        print(f"actions differ by up to {err}; skills {skills} vs {expected['skills']}")
        return 1
    print(f"matched {len(want)} actions (max difference {err:.2e}) and skills")
    return 0


if __name__ == "__main__":
    sys.exit(main())
