# SPDX-License-Identifier: BSD-3-Clause
"""The bindings against the C++ program: every committed config/seed_*.yaml built in Python as
dmp-rollout builds it (load_experiment reads the dmp, demo and obstacles sections with the
library's reader; the rollout section is read here), rolled out with run(), and compared with
`dmp-rollout --csv --json --exact`. With --exact the CSV's numbers have 17 significant digits
(they read back as the program's doubles): every state column of every row equals the Python
rollout's to 1e-12 (relative to max(1, |value|)). The JSON has 9 (%.9g): the summary's measures
(goal error, end speed, clearance, outcome and its place and time, the detector's thresholds),
printed the same way, must be the same text."""

import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROOT

import dmpfield as dm

pytestmark = pytest.mark.skipif(not dm.HAS_CONFIG, reason="built without yaml-cpp")

# Every committed seed_*.yaml (discrete, quaternion, pose and rhythmic DMPs).
SEEDS = sorted(p.name for p in (ROOT / "config").glob("seed_*.yaml"))


def json_text(value: float | None) -> str:
    return "null" if value is None or not math.isfinite(value) else f"{value:.9g}"


def min_clearance(obstacles: list[dm.Obstacle], ys: np.ndarray, dt: float) -> float:
    """The smallest surface distance of the rows ys to the obstacles where they are at each row."""
    clearance = math.inf
    moved = [dm.Obstacle(o.position, o.velocity, o.radius) for o in obstacles]
    for y in ys:
        clearance = min(clearance, dm.min_surface_distance(moved, y))
        for m in moved:
            m.advance(dt)
    return clearance


def python_rollout(path: Path) -> tuple:
    """The rollout of dmp-rollout's simulate() and run(): rows, the end state and the monitor."""
    exp = dm.load_experiment(str(path))
    section = (yaml.safe_load(path.read_text()) or {}).get("rollout") or {}
    scale = exp["time_scale"]
    params = exp["parameters"]
    pos, ori = exp["position"], exp["orientation"]
    duration_demo = (pos or ori)["t"][-1] - (pos or ori)["t"][0]
    dt = float(section.get("dt", 0.001))
    steps = round(float(section.get("duration", scale * duration_demo)) / dt)
    obstacles = exp["obstacles"]
    rhythmic = exp["rhythmic"]
    if rhythmic is not None:
        # src/nodes/dmp_rollout/rollout.cpp, simulate(): the anchor and amplitude as configured,
        # the start the demonstration's first sample mapped onto that cycle, g + r (y0 - g_demo),
        # with velocity r dy0 / time_scale; the default duration dmp.cycles periods.
        dmp = dm.RhythmicDmp(
            rhythmic["parameters"], pos["t"], pos["y"], pos["dy"], pos["ddy"], rhythmic["period"]
        )
        r = dm.RhythmicDmpRollout(dmp, scale)
        anchor = dmp.demo_anchor if rhythmic["anchor"] is None else rhythmic["anchor"]
        amplitude = rhythmic["amplitude"]
        r.set_anchor(anchor)
        r.set_amplitude(amplitude)
        r.reset(
            anchor + amplitude * (dmp.demo_start - dmp.demo_anchor),
            amplitude * dmp.demo_start_velocity / scale,
        )
        if "duration" not in section:
            steps = round(rhythmic["cycles"] * dmp.period * scale / dt)
        assert not {"start", "start_velocity"} & set(section), (
            f"{path.name}: rollout.start is not handled by this test"
        )
        return exp, r, r.run(dt, steps, obstacles), None, None, dt
    if pos is not None and ori is not None:
        dmp = dm.PoseDmp.from_demonstrations(params, pos, ori)
        r = dm.PoseDmpRollout(dmp, scale)
        goal, y0 = r.goal_position, r.position
    elif pos is not None:
        dmp = dm.DiscreteDmp(params, pos["t"], pos["y"], pos["dy"], pos["ddy"])
        r = dm.DiscreteDmpRollout(dmp, scale)
        goal, y0 = r.goal, r.position
    else:
        dmp = dm.QuaternionDmp(params, ori["t"], ori["q"], ori["omega"], ori["domega"])
        r = dm.QuaternionDmpRollout(dmp, scale)
        goal = y0 = None
    for key in (
        "start",
        "goal",
        "start_velocity",
        "start_orientation",
        "goal_orientation",
        "start_angular_velocity",
    ):
        assert key not in section, f"{path.name}: rollout.{key} is not handled by this test"
    monitor = settings = None
    if goal is not None:
        d = max(np.linalg.norm(goal - y0), 1e-9)
        tau = r.tau
        settings = dm.ProgressSettings(
            0.02 * d / tau if math.isnan(exp["stall_speed"]) else exp["stall_speed"],
            0.1 * tau if math.isnan(exp["stall_time"]) else exp["stall_time"],
            0.01 * d if math.isnan(exp["goal_tolerance"]) else exp["goal_tolerance"],
        )
        monitor = dm.ProgressMonitor(settings, len(y0))
        out = r.run(dt, steps, obstacles, monitor)
    else:
        out = r.run(dt, steps)
    return exp, r, out, monitor, settings, dt


@pytest.mark.parametrize("name", SEEDS)
def test_seed_config_equals_dmp_rollout(name: str, dmp_rollout: Path, tmp_path: Path) -> None:
    path = ROOT / "config" / name
    csv_path = tmp_path / "out.csv"
    run = subprocess.run(
        [str(dmp_rollout), str(path), "--csv", str(csv_path), "--json", "--exact"],
        capture_output=True,
        text=True,
        check=True,
    )
    summary = json.loads(run.stdout.strip().splitlines()[-1])
    lines = csv_path.read_text().splitlines()
    header = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:]]

    exp, r, out, monitor, settings, dt = python_rollout(path)
    columns = {"t": out["t"]}
    if "y" in out:
        for i in range(out["y"].shape[1]):
            columns[f"y{i + 1}"] = out["y"][:, i]
            columns[f"v{i + 1}"] = out["dy"][:, i]
    if "q" in out:
        for i, c in enumerate(("qw", "qx", "qy", "qz")):
            columns[c] = out["q"][:, i]
        for i, c in enumerate(("wx", "wy", "wz")):
            columns[c] = out["omega"][:, i]
    assert len(rows) == len(out["t"])
    for column, values in columns.items():
        index = header.index(column)
        printed = np.array([float(row[index]) for row in rows])
        error = np.abs(np.asarray(values) - printed) / np.maximum(1.0, np.abs(printed))
        worst = int(np.argmax(error))
        assert error[worst] <= 1e-12, (
            f"{name}: {column} row {worst}: {values[worst]!r} != {printed[worst]!r}"
        )

    assert summary["steps"] == len(out["t"]) - 1
    assert json_text(r.tau) == json_text(summary["tau"])
    if isinstance(r, dm.RhythmicDmpRollout):
        # No goal and no outcome: the period, the cycles, the end speed and the clearance.
        assert summary["goal_error"] is None and summary["outcome"] is None
        assert json_text(r.period) == json_text(summary["period"])
        assert json_text(r.cycles) == json_text(summary["cycles"])
        assert json_text(np.linalg.norm(out["dy"][-1])) == json_text(summary["end_speed"])
        if exp["obstacles"]:
            assert json_text(min_clearance(exp["obstacles"], out["y"], dt)) == json_text(
                summary["min_clearance"]
            )
        return
    if "y" in out:
        goal = r.goal_position if isinstance(r, dm.PoseDmpRollout) else r.goal
        y_end, v_end = out["y"][-1], out["dy"][-1]
        assert json_text(np.linalg.norm(y_end - goal)) == json_text(summary["goal_error"])
        assert json_text(np.linalg.norm(v_end)) == json_text(summary["end_speed"])
        if exp["obstacles"]:
            assert json_text(min_clearance(exp["obstacles"], out["y"], dt)) == json_text(
                summary["min_clearance"]
            )
        report = monitor.report()
        assert report.outcome.name == summary["outcome"]
        assert report.goal_blocked == summary["goal_blocked"]
        assert json_text(report.time) == json_text(summary["outcome_time"])
        assert [json_text(v) for v in report.position] == [
            json_text(v) for v in summary["outcome_position"]
        ]
        assert json_text(report.goal_distance) == json_text(summary["outcome_goal_distance"])
        obstacle = summary["outcome_obstacle"]
        assert report.obstacle == (-1 if obstacle is None else obstacle)
        assert json_text(report.clearance) == json_text(summary["outcome_clearance"])
        for key in ("stall_speed", "stall_time", "goal_tolerance"):
            assert json_text(getattr(settings, key)) == json_text(summary[key])
    if "q" in out:
        goal_q = r.goal_orientation if isinstance(r, dm.PoseDmpRollout) else r.goal
        assert json_text(dm.angle_between(out["q"][-1], goal_q)) == json_text(
            summary["goal_angle_error_rad"]
        )


def test_config_errors_name_file_and_key(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "dmp: {n_basis: 1}\ndemo: {type: min_accel, start: [0], goal: [1], duration: 1.0}\n"
    )
    with pytest.raises(ValueError, match=r"bad.yaml: dmp.n_basis"):
        dm.load_experiment(str(bad))
    with pytest.raises(ValueError, match="missing.yaml"):
        dm.load_experiment(str(tmp_path / "missing.yaml"))
