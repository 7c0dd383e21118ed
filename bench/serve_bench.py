#!/usr/bin/env python3
"""lotus serve's cost: round-trip latency and steps/s for 1 and 20 concurrent sessions, through the
websocket and scripts/lotus_client.py, against the same policy called in process (bench/serve_bench
on serve::PolicyBackend::step, the call the server makes). Two tiny trained runs: the state modality
and rgb at 64x64 (made under --out when missing). Medians of per-repeat medians, with the spread
(min..max over repeats); ratio = served / in process for the same batch.

    python3 bench/serve_bench.py --build build --out runs/serve-bench [--steps 100] [--repeats 5]
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "scripts"))
from lotus_client import LotusClient  # noqa: E402

RUNS = {
    "state": [],
    "rgb64": ["--set", "sim.image_size=64", "--set", 'policy.modality="rgb"'],
}


def ensure_run(lotus, out, name, extra):
    run = os.path.join(out, name)
    if not os.path.exists(os.path.join(run, "results.json")):
        cmd = [lotus, "run", "--preset", "tiny", "--suite", "tabletop-goal", "--algo", "lotus", "--out", run,
               "--set", f"data.dir={json.dumps(os.path.join(out, 'datasets'))}", "--set", "lifelong.num_tasks=2",
               "--no-report", "--quiet"] + extra + (["--resume"] if os.path.exists(run) else [])
        subprocess.run(cmd, check=True)
    return run


def first_frame(run, keys):
    plan = json.load(open(os.path.join(run, "plan.json")))
    with h5py.File(plan["tasks"][0]["dataset"], "r") as f:
        obs = f["data"]["demo_0"]["obs"]
        return plan["tasks"][0]["name"], {k: obs[k][0] for k in keys}


def served(lotus, run, sessions, steps, repeats):
    p = subprocess.Popen([lotus, "serve", run, "--port", "0", "--max-sessions", str(max(sessions)),
                          "--batch-wait-ms", "1", "--quiet"], stdout=subprocess.PIPE, text=True)
    try:
        url = p.stdout.readline().strip()
        out = {}
        with LotusClient(url) as client:
            keys = list(client.metadata()["observation"])
            task, frame = first_frame(run, keys)
            for b in sessions:
                ss = [client.start(task) for _ in range(b)]
                meds = []
                for _ in range(repeats):
                    t = []
                    for _ in range(steps):
                        t0 = time.perf_counter()
                        if b == 1:
                            ss[0].step(frame)
                        else:
                            client.step_many([(s, frame) for s in ss])
                        t.append(time.perf_counter() - t0)
                    meds.append(statistics.median(t))
                for s in ss:
                    s.close()
                out[b] = meds
        return out
    finally:
        p.terminate()
        p.wait(timeout=30)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", default="runs/serve-bench")
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    lotus = os.path.join(a.build, "apps", "lotus")
    bench = os.path.join(a.build, "bench", "serve_bench")
    sessions = [1, 20]
    rows = []
    for name, extra in RUNS.items():
        run = ensure_run(lotus, a.out, name, extra)
        r = subprocess.run([bench, "--run", run, "--sessions", ",".join(map(str, sessions)), "--steps", str(a.steps),
                            "--repeats", str(a.repeats)], check=True, capture_output=True, text=True)
        local = {x["sessions"]: x["seconds"] for x in json.loads(r.stdout)["results"]}
        remote = served(lotus, run, sessions, a.steps, a.repeats)
        for b in sessions:
            rows.append((name, b, local[b], remote[b]))
    print(f"{'policy':7} {'sessions':>8} {'in process ms/batch':>22} {'served ms/batch':>22} {'ratio':>6} "
          f"{'served steps/s':>15}")
    for name, b, lo, re in rows:
        ml, mr = statistics.median(lo), statistics.median(re)
        print(f"{name:7} {b:8d} {ml * 1e3:9.3f} ({min(lo) * 1e3:.3f}..{max(lo) * 1e3:.3f}) "
              f"{mr * 1e3:9.3f} ({min(re) * 1e3:.3f}..{max(re) * 1e3:.3f}) {mr / ml:6.2f} {b / mr:15.0f}")


if __name__ == "__main__":
    main()
