# SPDX-License-Identifier: BSD-3-Clause
"""Tests of tools/plot (the launcher of dmpfield_tools.plot), one ctest test per test function
(tests/plot/tests.cmake):

  test_rollout: dmp-rollout CSVs (2-D with a point obstacle, 6-DOF with a sphere) into PNGs; the
                clearances tools/plot computes equal dmp-rollout's --json ones, and a block-style
                obstacles list gives the same plot summary as the flow-style file;
  test_log:     a synthetic LCM log (PLANNER_STATE + IIWA_STATUS written with lcm.EventLog) into a
                PNG, with the summary's duration, clearance, velocity ratio, contacts and timing;
  test_errors:  a missing or malformed CSV, a missing or non-LCM log, a bad mode: exit 2, one line.

Environment (tests/plot/tests.cmake): DMPFIELD_ROOT the repository, DMPFIELD_BIN the build's bin/
(dmp-rollout), DMPFIELD_BUILD the build (python/ holds the LCM types). Skipped when the
repository's .venv is missing.
"""

import json
import os
import re
import struct
import subprocess
from pathlib import Path

import pytest

ROOT = Path(os.environ.get("DMPFIELD_ROOT") or Path(__file__).resolve().parents[2])
PLOT = ROOT / "tools" / "plot"
PYTHON = ROOT / ".venv" / "bin" / "python"

pytestmark = pytest.mark.skipif(
    not PYTHON.is_file(), reason=f"{PYTHON} is missing (tools/setup creates the .venv)"
)


def plot(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(PLOT), *map(str, args)], capture_output=True, text=True, check=False, timeout=120
    )


def check_png(path: Path) -> None:
    """A PNG (signature, IHDR first) of at least 1000 x 600 pixels and more than 20 kB."""
    assert path.is_file(), f"{path} was not written"
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    assert data[12:16] == b"IHDR", f"{path}: no IHDR chunk first"
    width, height = struct.unpack(">II", data[16:24])
    assert width >= 1000 and height >= 600, f"{path}: {width} x {height} pixels"
    assert len(data) > 20000, f"{path}: {len(data)} bytes, expected more than 20000"


def expect_error(*args: str | Path) -> str:
    """Exit code 2 and exactly one line on stderr starting with "plot: "; returns that line."""
    run = plot(*args)
    assert run.returncode == 2, f"{args}: exit code {run.returncode}, expected 2: {run.stderr}"
    lines = run.stderr.splitlines()
    assert len(lines) == 1, f"{args}: stderr is not one line: {run.stderr}"
    assert lines[0].startswith("plot: "), f"{args}: stderr: {run.stderr}"
    return lines[0]


def summary_number(pattern: str, text: str) -> float:
    found = re.search(pattern, text)
    assert found, f"no match for {pattern!r} in:\n{text}"
    return float(found.group(1))


def rollout_case(name: str, work: Path) -> str:
    """dmp-rollout on config/NAME.yaml, tools/plot rollout --config on its CSV; the clearances
    and deviation tools/plot prints equal dmp-rollout's --json ones. Returns tools/plot's output.
    """
    config = ROOT / "config" / f"{name}.yaml"
    csv = work / f"{name}.csv"
    rollout = subprocess.run(
        [str(Path(os.environ["DMPFIELD_BIN"]) / "dmp-rollout"), str(config)]
        + ["--csv", str(csv), "--json"],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    summary = json.loads(rollout.stdout.splitlines()[-1])
    run = plot("rollout", csv, "--config", config, "--out", work / f"{name}.png")
    assert run.returncode == 0, run.stderr
    print(run.stdout)
    check_png(work / f"{name}.png")
    pairs = [
        (r"min clearance ([-0-9.e]+) at", "min_clearance"),
        (r"\(demonstration ([-0-9.e]+)\)", "demo_min_clearance"),
        (r"max \|y - y_demo\| ([-0-9.e]+) at", "max_deviation_from_demo"),
    ]
    for pattern, key in pairs:
        assert summary_number(pattern, run.stdout) == pytest.approx(summary[key], abs=1e-3), key
    return run.stdout


@pytest.mark.skipif("DMPFIELD_BIN" not in os.environ, reason="DMPFIELD_BIN names no build")
def test_rollout(tmp_path: Path) -> None:
    on_path = rollout_case("seed_2d_obstacle_on_path", tmp_path)
    six_dof = rollout_case("seed_6dof_obstacle", tmp_path)
    assert "max angle to demo" in six_dof
    block = tmp_path / "block.yaml"
    block.write_text(
        "# The obstacle of config/seed_2d_obstacle_on_path.yaml as a block map.\n"
        "obstacles:\n"
        "  - position: [-0.5,\n"
        "               0]   # a flow list over two lines\n"
        "    radius: 0.0\n"
        "    field: dynamic\n"
        "rollout: {dt: 0.001}\n",
        encoding="utf-8",
    )
    csv = tmp_path / "seed_2d_obstacle_on_path.csv"
    run = plot("rollout", csv, "--config", block, "--out", tmp_path / "block.png")
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines()[0] == on_path.splitlines()[0], "block-style obstacles"
    check_png(tmp_path / "block.png")


def write_synthetic_log(path: Path) -> None:
    """200 ticks of 1 ms from utime 1 s: joint 4 at half its limit at tick 100, the planner's
    clearance 0.05 m at tick 120, the simulator's flange clearance +inf (no obstacle) for 10
    ticks then 0.04 m at tick 130, the arm's always +inf, contacts in ticks 150..152, tracking
    2 mm; the planner holding in ticks 180..189."""
    import lcm

    from dmpfield_tools.messages import lcm_types

    types = lcm_types()
    log = lcm.EventLog(str(path), "w", overwrite=True)
    contacts_total = 0
    for k in range(200):
        utime = 1_000_000 + 1000 * k
        status = types.iiwa_status_t()
        status.utime = utime
        status.num_joints = 7
        status.joint_position_measured = [0.0] * 7
        joint_4 = -0.6545 * (1 - abs(k - 100) / 100)  # rad/s, limit 1.309
        status.joint_velocity_estimated = [0.0, 0.0, 0.0, joint_4, 0.0, 0.0, 0.1]
        status.joint_velocity_commanded = [0.0] * 7
        status.joint_torque_measured = [0.0] * 7
        status.num_contacts = 1 if 150 <= k < 153 else 0
        contacts_total += status.num_contacts
        status.contacts_total = contacts_total
        status.num_obstacles = 1
        status.sim_time = 1.0 + 0.001 * k
        status.flange_clearance = float("inf") if k < 10 else 0.04 + 0.002 * abs(k - 130)
        status.arm_clearance = float("inf")
        state = types.planner_state_t()
        state.utime = utime
        planner_state_t = types.planner_state_t
        state.state = planner_state_t.APPROACHING if k < 20 else planner_state_t.RUNNING
        if 180 <= k < 190:
            state.state = planner_state_t.HOLDING
        state.desired_position = [0.001 * k, 0.0, 0.5]
        state.desired_orientation = [1.0, 0.0, 0.0, 0.0]
        state.measured_position = [0.001 * k, 0.002, 0.5]
        state.measured_orientation = [1.0, 0.0, 0.0, 0.0]
        state.min_clearance = 0.05 + 0.001 * abs(k - 120)
        state.goal_position_error = 0.2 * (1 - k / 200)
        state.goal_orientation_error = 0.1 * (1 - k / 200)
        state.num_obstacles = 1
        state.tick_compute_us = 105.0 if k == 50 else 5.0
        state.commands_sent = k
        log.write_event(utime, "IIWA_STATUS", status.encode())
        log.write_event(utime, "PLANNER_STATE", state.encode())
    log.close()


def test_log(tmp_path: Path) -> None:
    log = tmp_path / "synthetic.lcmlog"
    write_synthetic_log(log)
    run = plot("log", log, "--out", tmp_path / "synthetic.png")
    assert run.returncode == 0, run.stderr
    print(run.stdout)
    check_png(tmp_path / "synthetic.png")
    for line in [
        "400 events (IIWA_STATUS 200, PLANNER_STATE 200)",
        "duration: 0.199 s",
        "approaching from 0.000 s, running from 0.020 s, holding from 0.180 s, "
        "running from 0.190 s",
        "planner flange 0.0500 m at 0.12 s",
        "sim flange 0.0400 m at 0.13 s",
        "sim arm no obstacle",
        "max velocity ratio |qd_i|/limit_i: 0.500 (joint 4 at 0.10 s)",
        "max tracking error |p_desired - p_measured| 2 mm",
        "contacts: 3 statuses with contacts (contacts_total 3)",
        "max 105.0 us",
    ]:
        assert line in run.stdout, f"expected {line!r} in the output:\n{run.stdout}"
    # The limits are the URDF's: with joint 4's halved, the same speeds reach it.
    urdf = (ROOT / "config" / "robots" / "iiwa14.urdf").read_text(encoding="utf-8")
    slow_text = re.sub(r'velocity="1\.309[0-9]*"', 'velocity="0.6545"', urdf)
    assert 'velocity="0.6545"' in slow_text, "slow.urdf: joint 4's limit not replaced"
    slow = tmp_path / "slow.urdf"
    slow.write_text(slow_text, encoding="utf-8")
    run = plot("log", log, "--urdf", slow, "--out", tmp_path / "slow.png")
    assert run.returncode == 0, run.stderr
    assert "max velocity ratio |qd_i|/limit_i: 1.000 (joint 4 at 0.10 s)" in run.stdout
    expect_error("log", log, "--urdf", tmp_path / "missing.urdf")


def test_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.csv"
    bad.write_text("t,y1,y2\n0,1,2\n0.001,1,x\n", encoding="utf-8")
    text_log = tmp_path / "text.lcmlog"
    text_log.write_text("not a log\n", encoding="utf-8")
    expect_error("rollout", tmp_path / "missing.csv")
    assert "bad.csv:3: y2 = 'x'" in expect_error("rollout", bad), "no file:line"
    good = tmp_path / "good.csv"
    good.write_text("t,y1,y2\n0,0,0\n0.1,1,1\n", encoding="utf-8")
    expect_error("rollout", good, "--config", tmp_path / "missing.yaml")
    three = tmp_path / "three.yaml"
    three.write_text("obstacles:\n  - {position: [1, 2, 3]}\n", encoding="utf-8")
    expect_error("rollout", good, "--config", three)
    expect_error("log", tmp_path / "missing.lcmlog")
    expect_error("log", text_log)
    expect_error("draw", bad)
    expect_error()
    run = plot("--help")
    assert run.returncode == 0
    assert "tools/plot rollout CSV [--config YAML] [--out PNG]" in run.stdout
    assert "tools/plot log LCMLOG [--out PNG]" in run.stdout
    assert not (tmp_path / "bad.png").exists(), "a PNG was written for a bad CSV"
