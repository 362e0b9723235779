#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""dmpfield against movement_primitives 0.9.1 and against the 790ad77 build, side by side.

Run by hand or by tools/bench. Never a dependency of the project: movement_primitives lives in
its own venv (.venv-bench at the repository root, git-ignored), made here with pinned versions
from PyPI (numpy, scipy, cython, pytransform3d first, then movement_primitives with
--no-build-isolation so that its Cython step builds against them).

The same workloads on each side (issue #22): a 7-D DMP learned from 10 s at 1 kHz of sin(t)
(10 001 samples) with N 100 and N 1000 basis functions a dimension, one 1 ms step; a 6-DOF DMP
(position + quaternion, N 100) learned from 10 001 samples of a straight line at constant
orientation, one step. dmpfield's side is tests/bench/step_workloads.cpp compiled the same way
(-O3 -DNDEBUG) against this tree's sources and against a git worktree of 790ad77 in a temp dir.
The planner's whole-arm tick with 16 and 64 obstacles near the links (issue #22's tick targets) is
this tree's `dmp-bench --tick --cpu-time --json` (the build in build/, or --dmp-bench), a fourth
side of the rounds. The four run in alternating rounds (the order rotates each round); the table
gives medians over the rounds and the ratios. Every side measures CPU time of its process (one
thread), so that the time it spends preempted by other load does not count; caches and memory are
still shared.
Timing depends on the machine and its load: report the ratios, not the absolute times, and say
what else ran.

Exit codes: 0 done, 1 a step failed (install, build, a run), 2 bad command line.
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OLD_COMMIT = "790ad77"
# Pinned: the versions this comparison was measured with (PyPI).
PINNED_FIRST = [
    "numpy==2.4.6",
    "scipy==1.17.1",
    "cython==3.3.2",
    "pytransform3d==3.18.0",
    "setuptools==84.2.1",
    "wheel==0.48.0",
]
PINNED_PEER = "movement_primitives==0.9.1"
KEYS = [
    ("joint7_N100_step_us", "7-D step, N 100", "us"),
    ("joint7_N1000_step_us", "7-D step, N 1000", "us"),
    ("cart6_N100_step_us", "6-DOF step, N 100", "us"),
    ("joint7_N100_fit_ms", "7-D fit, N 100, 10 001 samples", "ms"),
    ("joint7_N1000_fit_ms", "7-D fit, N 1000, 10 001 samples", "ms"),
    ("cart6_N100_fit_ms", "6-DOF fit, N 100, 10 001 samples", "ms"),
]
# The targets: ratio movement_primitives / dmpfield, and dmpfield / 790ad77.
TARGET_PEER = {"step": 150.0, "fit": 100.0}
TARGET_OLD = 0.6
# The whole-arm tick (dmp-bench --tick's keys), us, and its targets.
TICK_KEYS = [
    (
        "planner_tick_whole_arm_obstacles16_us",
        "planner tick, whole-arm avoidance, 16 obstacles",
        10.0,
    ),
    (
        "planner_tick_whole_arm_obstacles64_us",
        "planner tick, whole-arm avoidance, 64 obstacles",
        25.0,
    ),
]

# The movement_primitives side, run with the bench venv's python (its own process): its default
# step function (rk4-cython when its Cython extension built, as here), 7 batches of 2000 steps;
# one fit per round (a fit takes about a second; the medians are over the rounds).
PEER_WORKER = r"""
import json, sys, time
import numpy as np
from movement_primitives.dmp import DMP, CartesianDMP

def per_call(f, calls, repeats=7):
    # CPU time of the process (one thread: no BLAS threads), as step_workloads.cpp measures.
    batches = []
    for _ in range(repeats):
        start = time.process_time()
        for _ in range(calls):
            f()
        batches.append((time.process_time() - start) / calls)
    return sorted(batches)[len(batches) // 2]

out = {}
T = np.linspace(0.0, 10.0, 10001)
for n in (100, 1000):
    Y = np.tile(np.sin(T)[:, None], (1, 7))
    dmp = DMP(n_dims=7, execution_time=10.0, dt=0.001, n_weights_per_dim=n)
    out["joint7_N%d_fit_ms" % n] = 1e3 * per_call(lambda: dmp.imitate(T, Y), 1, 1)
    dmp.imitate(T, Y)
    dmp.configure(start_y=Y[0], goal_y=Y[-1])
    state = {"y": Y[0].copy(), "yd": np.zeros(7), "k": 0}
    def step():
        if state["k"] >= 10000:
            dmp.reset()
            state.update(y=Y[0].copy(), yd=np.zeros(7), k=0)
        state["y"], state["yd"] = dmp.step(state["y"], state["yd"])
        state["k"] += 1
    out["joint7_N%d_step_us" % n] = 1e6 * per_call(step, 2000)
start, goal = np.array([0.4, -0.2, 0.8]), np.array([-0.2, 0.4, 1.0])
q0 = np.array([0.68512454, -0.17494102, 0.68512454, -0.17494102])
q0 /= np.linalg.norm(q0)
P = start + (goal - start) * (T / 10.0)[:, None]
Y = np.hstack([P, np.tile(q0, (len(T), 1))])
dmp = CartesianDMP(execution_time=10.0, dt=0.001, n_weights_per_dim=100)
out["cart6_N100_fit_ms"] = 1e3 * per_call(lambda: dmp.imitate(T, Y), 1, 1)
dmp.imitate(T, Y)
dmp.configure(start_y=Y[0], goal_y=Y[-1])
state = {"y": Y[0].copy(), "yd": np.zeros(6), "k": 0}
def step():
    if state["k"] >= 10000:
        dmp.reset()
        state.update(y=Y[0].copy(), yd=np.zeros(6), k=0)
    state["y"], state["yd"] = dmp.step(state["y"], state["yd"])
    state["k"] += 1
out["cart6_N100_step_us"] = 1e6 * per_call(step, 2000)
print(json.dumps(out))
"""


def run(command: list[str], **kwargs: object) -> None:
    print("+ " + " ".join(command), file=sys.stderr, flush=True)
    subprocess.run(command, check=True, **kwargs)


def ensure_venv(venv: str) -> str:
    python = os.path.join(venv, "bin", "python")
    marker = os.path.join(venv, "peers-installed")
    if os.path.exists(marker):
        return python
    if not os.path.exists(python):
        run([sys.executable, "-m", "venv", venv])
    pip = [python, "-m", "pip", "install", "--disable-pip-version-check", "-q"]
    run(pip + PINNED_FIRST)
    run(pip + ["--no-build-isolation", PINNED_PEER])
    with open(marker, "w") as f:
        f.write("\n".join(PINNED_FIRST + [PINNED_PEER]) + "\n")
    return python


def build_workloads(tree: str, out: str) -> None:
    sources = []
    for folder in ("src/dmp", "src/demo"):
        sources += sorted(
            os.path.join(tree, folder, name)
            for name in os.listdir(os.path.join(tree, folder))
            if name.endswith(".cpp")
        )
    compiler = os.environ.get("CXX", "c++")
    run(
        [
            "nice",
            "-n",
            "10",
            compiler,
            "-std=c++17",
            "-O3",
            "-DNDEBUG",
            "-I" + os.path.join(tree, "include"),
            "-I/usr/include/eigen3",
            os.path.join(ROOT, "tests", "bench", "step_workloads.cpp"),
        ]
        + sources
        + ["-o", out]
    )


def build_old(work: str) -> str:
    """step_workloads against a git worktree of OLD_COMMIT in `work` (removed afterwards)."""
    tree = os.path.join(work, "dmpfield-" + OLD_COMMIT)
    run(
        ["git", "-C", ROOT, "worktree", "add", "--detach", tree, OLD_COMMIT],
        stdout=subprocess.DEVNULL,
    )
    try:
        out = os.path.join(work, "workloads-" + OLD_COMMIT)
        build_workloads(tree, out)
        return out
    finally:
        run(["git", "-C", ROOT, "worktree", "remove", "--force", tree])


def measure(command: list[str]) -> dict[str, float]:
    # One core on every side: no BLAS or OpenMP threads in numpy/scipy.
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    text = subprocess.run(command, check=True, capture_output=True, text=True, env=env).stdout
    return json.loads(text.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=3, help="alternating rounds (default 3)")
    parser.add_argument(
        "--venv",
        default=os.path.join(ROOT, ".venv-bench"),
        help="movement_primitives' venv (default .venv-bench)",
    )
    parser.add_argument("--json", metavar="FILE", help="also write every round's numbers here")
    parser.add_argument(
        "--dmp-bench",
        default=os.path.join(ROOT, "build", "bin", "dmp-bench"),
        help="this tree's dmp-bench, for the tick (default build/bin/dmp-bench: tools/setup)",
    )
    parser.add_argument(
        "--work",
        metavar="DIR",
        help="keep the two builds here and reuse them (default: a temp dir, removed at the end)",
    )
    args = parser.parse_args()
    if args.rounds < 1:
        parser.error("--rounds must be >= 1")

    if not os.access(args.dmp_bench, os.X_OK):
        parser.error(f"--dmp-bench {args.dmp_bench}: no such program (build the tree: tools/setup)")
    python = ensure_venv(args.venv)
    work = args.work or tempfile.mkdtemp(prefix="dmpfield-peers-")
    os.makedirs(work, exist_ok=True)
    try:
        new = os.path.join(work, "workloads-today")
        if not (args.work and os.path.exists(new)):
            build_workloads(ROOT, new)
        old = os.path.join(work, "workloads-" + OLD_COMMIT)
        if not (args.work and os.path.exists(old)):
            old = build_old(work)
        worker = os.path.join(work, "peer_worker.py")
        with open(worker, "w") as f:
            f.write(PEER_WORKER)
        sides = {
            "dmpfield": [new],
            OLD_COMMIT: [old],
            "movement_primitives": [python, worker],
            "tick": [args.dmp_bench, "--tick", "--cpu-time", "--json"],
        }
        order = list(sides)
        rounds = {name: [] for name in sides}
        for r in range(args.rounds):
            shift = r % len(order)
            for name in order[shift:] + order[:shift]:
                started = time.time()
                rounds[name].append(measure(sides[name]))
                print(
                    f"round {r + 1}: {name} ({time.time() - started:.0f} s)",
                    file=sys.stderr,
                    flush=True,
                )
    finally:
        if not args.work:
            shutil.rmtree(work, ignore_errors=True)

    medians = {
        name: {key: statistics.median(run[key] for run in runs) for key, _, _ in KEYS}
        for name, runs in rounds.items()
        if name != "tick"
    }
    medians["tick"] = {
        key: statistics.median(run[key] for run in rounds["tick"]) for key, _, _ in TICK_KEYS
    }
    ours, peer, older = (medians["dmpfield"], medians["movement_primitives"], medians[OLD_COMMIT])
    print(
        f"medians of {args.rounds} alternating rounds (load average "
        f"{os.getloadavg()[0]:.1f} at the end)"
    )
    print(
        "| workload | dmpfield | movement_primitives | ratio | target | "
        f"{OLD_COMMIT} | dmpfield / {OLD_COMMIT} |"
    )
    print("|---|---|---|---|---|---|---|")
    met = True
    for key, what, unit in KEYS:
        kind = "step" if key.endswith("step_us") else "fit"
        ratio = peer[key] / ours[key]
        against_old = ours[key] / older[key]
        peer_ok = ratio >= TARGET_PEER[kind]
        old_target = ""
        old_ok = True
        if key.startswith("joint7") and kind == "step":
            old_ok = against_old <= TARGET_OLD
            old_target = " (target <= {:.1f}{})".format(TARGET_OLD, "" if old_ok else ", missed")
        met = met and peer_ok and old_ok
        print(
            "| {} | {:.4g} {} | {:.4g} {} | {:.0f}x | >= {:.0f}x{} | {:.4g} {} | {:.2f}{} |".format(
                what,
                ours[key],
                unit,
                peer[key],
                unit,
                ratio,
                TARGET_PEER[kind],
                "" if peer_ok else " (missed)",
                older[key],
                unit,
                against_old,
                old_target,
            )
        )
    print()
    print("| workload | dmpfield (median) | every round | target |")
    print("|---|---|---|---|")
    for key, what, target in TICK_KEYS:
        ok = medians["tick"][key] <= target
        met = met and ok
        each = " / ".join(f"{run[key]:.3g}" for run in rounds["tick"])
        print(
            "| {} | {:.3g} us | {} | <= {:.0f} us{} |".format(
                what, medians["tick"][key], each, target, "" if ok else " (missed)"
            )
        )
    print("targets %s" % ("met" if met else "not all met"))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"rounds": rounds, "medians": medians}, f, indent=1)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except subprocess.CalledProcessError as error:
        print(f"peers: {' '.join(error.cmd)} failed (exit {error.returncode})", file=sys.stderr)
        sys.exit(1)
