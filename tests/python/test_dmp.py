# SPDX-License-Identifier: BSD-3-Clause
"""DmpParameters and the discrete, quaternion and 6-DOF DMPs: learning from arrays, stepping,
whole rollouts, goal and tau changes, and the refusals of bad arguments (ValueError naming the
argument) and of wrong shapes and dtypes (naming the shape)."""

import math
from pathlib import Path

import numpy as np
import pytest

import dmpfield as dm


def demo_2d(n: int = 2001, duration: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    t = np.linspace(0.0, duration, n)
    y = np.stack([np.sin(t), 1.0 - np.cos(2.0 * t)], axis=1)
    return t, y


def test_version_is_the_projects(root: Path) -> None:
    text = (root / "CMakeLists.txt").read_text()
    assert f"project(dmpfield VERSION {dm.__version__} " in text


def test_parameters_defaults_and_validation() -> None:
    p = dm.DmpParameters()
    assert p.alpha_z == 25.0 and math.isnan(p.beta_z) and p.beta == pytest.approx(25.0 / 4)
    p = dm.DmpParameters(
        alpha_z=40.0,
        beta_z=10.0,
        n_basis=20,
        substeps=2,
        forcing_scaling=dm.ForcingScaling.goal_minus_start,
        forcing_gate=dm.ForcingGate.after_tau,
        regression=dm.Regression.locally_weighted,
    )
    assert p.beta == 10.0 and p.n_basis == 20 and "n_basis=20" in repr(p)
    with pytest.raises(ValueError, match="n_basis"):
        dm.DmpParameters(n_basis=1)
    with pytest.raises(ValueError, match="alpha_z"):
        dm.DmpParameters(alpha_z=-1.0)
    p.substeps = 0
    with pytest.raises(ValueError, match="substeps"):
        p.validate()


def test_every_parameter_reads_back_and_the_models_keep_theirs() -> None:
    p = dm.DmpParameters(
        alpha_x=2.0,
        gate_window=0.05,
        regularization=1e-8,
        forcing_scaling=dm.ForcingScaling.none,
        forcing_gate=dm.ForcingGate.none,
        regression=dm.Regression.least_squares,
    )
    assert (p.alpha_x, p.gate_window, p.regularization) == (2.0, 0.05, 1e-8)
    assert p.forcing_scaling == dm.ForcingScaling.none and p.forcing_gate == dm.ForcingGate.none
    assert p.regression == dm.Regression.least_squares
    t, y = demo_2d()
    dmp = dm.DiscreteDmp(p, t, y)
    assert dmp.parameters.alpha_x == 2.0 and dmp.parameters.n_basis == p.n_basis
    # The phase runs faster with a larger alpha_x: after the same time it is smaller.
    slow = dm.DiscreteDmpRollout(dm.DiscreteDmp(dm.DmpParameters(alpha_x=1.0), t, y))
    fast = dm.DiscreteDmpRollout(dmp)
    for _ in range(100):
        slow.step(0.01)
        fast.step(0.01)
    assert fast.phase < slow.phase
    tq = np.linspace(0.0, 1.0, 101)
    q = np.array([dm.slerp(np.array([1.0, 0, 0, 0]), np.array([0.0, 0, 0, 1.0]), s) for s in tq])
    assert dm.QuaternionDmp(p, tq, q).parameters.alpha_x == 2.0
    rp = dm.RhythmicParameters(regularization=1e-6)
    assert rp.regularization == 1e-6


def test_discrete_dmp_reproduces_its_demonstration_and_converges() -> None:
    t, y = demo_2d()
    dmp = dm.DiscreteDmp(dm.DmpParameters(alpha_z=50.0, n_basis=100), t, y)
    assert dmp.dimensions == 2 and dmp.demo_duration == pytest.approx(2.0)
    assert dmp.weights.shape == (100, 2) and dmp.weights.dtype == np.float64
    np.testing.assert_array_equal(dmp.demo_start, y[0])
    np.testing.assert_array_equal(dmp.demo_goal, y[-1])
    out = dm.DiscreteDmpRollout(dmp).run(0.001, 2000)
    assert out["t"].shape == (2001,)
    assert out["y"].shape == (2001, 2) and out["dy"].shape == (2001, 2)
    assert np.max(np.linalg.norm(out["y"] - y, axis=1)) < 0.01
    long = dm.DiscreteDmpRollout(dmp).run(0.001, 30000)  # 15 T: x = e^-15
    assert np.linalg.norm(long["y"][-1] - y[-1]) < 1e-4


def test_step_matches_run_and_goal_and_tau_changes() -> None:
    t, y = demo_2d()
    dmp = dm.DiscreteDmp(dm.DmpParameters(n_basis=30), t, y)
    stepped = dm.DiscreteDmpRollout(dmp)
    rows = [stepped.position]
    for _ in range(500):
        stepped.step(0.002)
        rows.append(stepped.position)
    out = dm.DiscreteDmpRollout(dmp).run(0.002, 500)
    np.testing.assert_array_equal(np.array(rows), out["y"])
    assert stepped.time == pytest.approx(1.0) and 0 < stepped.phase < 1

    r = dm.DiscreteDmpRollout(dmp, time_scale=2.0)
    assert r.tau == pytest.approx(4.0)
    r.set_goal([1.0, 2.0])
    np.testing.assert_array_equal(r.goal, [1.0, 2.0])
    r.set_time_scale(1.0)
    assert r.tau == pytest.approx(2.0)
    end = r.run(0.001, 30000)["y"][-1]
    assert np.linalg.norm(end - [1.0, 2.0]) < 1e-3
    r.reset(y[0], [0.0, 0.0])
    assert r.time == 0.0 and r.phase == 1.0
    r.resume(0.5, y[500], [0.0, 0.0])
    assert r.time == 0.5
    r.step(0.001, np.zeros(2))
    assert np.all(np.isfinite(r.velocity)) and r.acceleration.shape == (2,)


def test_from_weights_is_the_learned_model() -> None:
    t, y = demo_2d()
    p = dm.DmpParameters(n_basis=25)
    learned = dm.DiscreteDmp(p, t, y)
    rebuilt = dm.DiscreteDmp.from_weights(
        p,
        learned.weights,
        learned.demo_start,
        learned.demo_goal,
        learned.demo_start_velocity,
        learned.demo_duration,
    )
    a = dm.DiscreteDmpRollout(learned).run(0.001, 1000)["y"]
    b = dm.DiscreteDmpRollout(rebuilt).run(0.001, 1000)["y"]
    np.testing.assert_array_equal(a, b)


def test_bad_arguments_raise_value_error_naming_them() -> None:
    t, y = demo_2d()
    dmp = dm.DiscreteDmp(dm.DmpParameters(n_basis=10), t, y)
    r = dm.DiscreteDmpRollout(dmp)
    with pytest.raises(ValueError, match="dt = -1"):
        r.step(-1.0)
    with pytest.raises(ValueError, match="dt = nan"):
        r.run(math.nan, 10)
    with pytest.raises(ValueError, match="steps"):
        r.run(0.001, 0)
    with pytest.raises(ValueError, match="time_scale"):
        r.set_time_scale(0.0)
    with pytest.raises(ValueError, match="time_scale"):
        dm.DiscreteDmpRollout(dmp, time_scale=-1.0)
    with pytest.raises(ValueError, match="goal: expected finite"):
        r.set_goal([math.nan, 0.0])
    with pytest.raises(ValueError, match="t = -1"):
        r.resume(-1.0, y[0], [0, 0])
    with pytest.raises(ValueError, match="coupling"):
        r.step(0.001, [math.inf, 0.0])
    with pytest.raises(ValueError, match="strictly increas|increas"):
        dm.DiscreteDmp(dm.DmpParameters(), t[::-1].copy(), y)


def test_wrong_shapes_and_dtypes_are_refused_with_the_shape() -> None:
    t, y = demo_2d()
    p = dm.DmpParameters(n_basis=10)
    with pytest.raises(ValueError, match=r"y: expected shape \(T, D\).*got shape \(2001,\)"):
        dm.DiscreteDmp(p, t, y[:, 0])
    with pytest.raises(ValueError, match=r"got shape \(2000, 2\)"):
        dm.DiscreteDmp(p, t, y[1:])
    with pytest.raises(ValueError, match="dtype float32"):
        dm.DiscreteDmp(p, t, y.astype(np.float32))
    with pytest.raises(ValueError, match="dtype int64"):
        dm.DiscreteDmp(p, np.arange(10), np.zeros((10, 1)))
    dmp = dm.DiscreteDmp(p, t, y)
    r = dm.DiscreteDmpRollout(dmp)
    with pytest.raises(ValueError, match=r"goal: expected shape \(D,\), got shape \(3,\)"):
        r.set_goal([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="expected a float64 array"):
        r.set_goal("ab")


def test_views_are_read_in_place_and_strided_inputs_work() -> None:
    t, y = demo_2d()
    wide = np.zeros((len(t), 4))
    wide[:, ::2] = y
    p = dm.DmpParameters(n_basis=20)
    a = dm.DiscreteDmpRollout(dm.DiscreteDmp(p, t, y)).run(0.001, 100)["y"]
    b = dm.DiscreteDmpRollout(dm.DiscreteDmp(p, t, wide[:, ::2])).run(0.001, 100)["y"]
    np.testing.assert_array_equal(a, b)


def quaternion_demo(n: int = 1001, duration: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    q1 = dm.quaternion_exp([0.0, 0.0, 0.6])
    return dm.slerp_trajectory(q0, q1, duration, duration / (n - 1), cubic=True)


def test_quaternion_dmp_reaches_its_goal_and_stays_unit() -> None:
    demo = quaternion_demo()
    dmp = dm.QuaternionDmp(
        dm.DmpParameters(n_basis=30), demo["t"], demo["q"], demo["omega"], demo["domega"]
    )
    assert dmp.weights.shape == (30, 3) and dmp.demo_goal.shape == (4,)
    r = dm.QuaternionDmpRollout(dmp)
    out = r.run(0.001, 10000)
    assert out["q"].shape == (10001, 4) and out["omega"].shape == (10001, 3)
    np.testing.assert_allclose(np.linalg.norm(out["q"], axis=1), 1.0, atol=1e-12)
    assert dm.angle_between(out["q"][-1], demo["q"][-1]) < 1e-3
    r2 = dm.QuaternionDmpRollout(dmp)
    r2.set_goal(dm.quaternion_exp([0.3, 0.0, 0.0]))
    r2.set_time_scale(0.5)
    r2.run(0.001, 10000)
    assert dm.angle_between(r2.orientation, r2.goal) < 1e-3
    r2.reset([1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    r2.step(0.001, [0.0, 0.0, 0.1])
    assert r2.time == pytest.approx(0.001) and r2.angular_velocity.shape == (3,)
    r2.resume(0.2, demo["q"][200], demo["omega"][200])
    assert r2.phase < 1.0
    with pytest.raises(ValueError, match="q0: expected a unit quaternion"):
        r2.reset([2.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"q: expected shape \(T, 4\)"):
        dm.QuaternionDmp(dm.DmpParameters(), demo["t"], demo["q"][:, :3])


def test_pose_dmp_on_one_phase() -> None:
    demo = quaternion_demo(2001, 2.0)
    t = demo["t"]
    position = np.stack([0.5 + 0.1 * t, 0.2 * np.sin(t), 0.4 + 0.0 * t], axis=1)
    dmp = dm.PoseDmp(dm.DmpParameters(n_basis=40), t, position, demo["q"])
    assert dmp.position.dimensions == 3 and dmp.orientation.weights.shape == (40, 3)
    r = dm.PoseDmpRollout(dmp)
    out = r.run(0.001, 2000)
    assert np.max(np.linalg.norm(out["y"] - position, axis=1)) < 0.01
    assert dm.angle_between(out["q"][-1], demo["q"][-1]) < 0.01
    r.set_goal([0.6, 0.1, 0.5], [1.0, 0.0, 0.0, 0.0])
    r.set_time_scale(1.5)
    out = r.run(0.001, 40000)
    assert np.linalg.norm(out["y"][-1] - [0.6, 0.1, 0.5]) < 1e-3
    assert dm.angle_between(r.orientation, [1.0, 0.0, 0.0, 0.0]) < 1e-3
    r.reset(position[0], [0, 0, 0], demo["q"][0], [0, 0, 0])
    r.step(0.001, [0.0, 0.0, 1.0], [0.0, 0.0, 0.0])
    assert r.velocity[2] > 0.0
    assert r.goal_position.shape == (3,) and r.goal_orientation.shape == (4,)
    assert r.tau == pytest.approx(3.0) and r.time == pytest.approx(0.001) and r.phase < 1.0
    with pytest.raises(ValueError, match=r"position: expected shape \(T, 3\)"):
        dm.PoseDmp(dm.DmpParameters(), t, position[:, :2], demo["q"])
    both = dm.PoseDmp.from_demonstrations(
        dm.DmpParameters(n_basis=40), {"t": t, "y": position}, {"t": t, "q": demo["q"]}
    )
    assert both.demo_duration == pytest.approx(2.0)


def test_quaternion_maps() -> None:
    r = np.array([0.1, -0.2, 0.3])
    q = dm.quaternion_exp(r)
    np.testing.assert_allclose(dm.quaternion_log(q), r, atol=1e-15)
    identity = [1.0, 0.0, 0.0, 0.0]
    np.testing.assert_allclose(dm.rotation_error(q, identity), 2 * r, atol=1e-14)
    assert dm.angle_between(identity, q) == pytest.approx(2 * np.linalg.norm(r))
    half = dm.slerp(identity, q, 0.5)
    assert dm.angle_between(identity, half) == pytest.approx(np.linalg.norm(r))


def test_min_accel_trajectory_is_exact_at_the_ends() -> None:
    d = dm.min_accel_trajectory([0.0, 1.0], [1.0, -1.0], [0.0, 0.0], [0.0, 0.0], 1.0, 0.01)
    assert d["t"].shape == (101,) and d["y"].shape == (101, 2)
    np.testing.assert_allclose(d["y"][0], [0.0, 1.0])
    np.testing.assert_allclose(d["y"][-1], [1.0, -1.0])
    np.testing.assert_allclose(d["dy"][[0, -1]], 0.0, atol=1e-12)


def test_stubs_name_every_public_name() -> None:
    import ast
    from pathlib import Path

    stub = Path(dm._core.__file__).with_name("_core.pyi")
    tree = ast.parse(stub.read_text())
    names = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    names |= {t.id for n in tree.body if isinstance(n, ast.AnnAssign) for t in [n.target]}
    names |= {
        t.id
        for n in tree.body
        if isinstance(n, ast.Assign)
        for t in n.targets
        if isinstance(t, ast.Name)
    }
    public = {n for n in dir(dm._core) if not n.startswith("_")}
    assert public - names == set()
    assert "numpy.typing.ArrayLike" in stub.read_text()
