# SPDX-License-Identifier: BSD-3-Clause
"""RhythmicParameters, RhythmicDmp, RhythmicDmpRollout and estimate_period: learning a periodic
demonstration from arrays, run() against stepping, the anchor, amplitude and tau changes, and the
refusals of bad arguments (ValueError naming the argument)."""

import math

import numpy as np
import pytest

import dmpfield as dm

PERIOD = 1.5  # s


def sine_demo(cycles: int = 3, n_per_period: int = 1500) -> tuple[np.ndarray, np.ndarray]:
    """Two dimensions of one period PERIOD (the second with its second harmonic), offset."""
    t = np.linspace(0.0, cycles * PERIOD, cycles * n_per_period + 1)
    w = 2.0 * np.pi / PERIOD
    y = np.stack(
        [0.5 + 0.1 * np.sin(w * t), -0.2 + 0.05 * np.cos(w * t) + 0.02 * np.sin(2.0 * w * t)],
        axis=1,
    )
    return t, y


def test_parameters_defaults_and_validation() -> None:
    p = dm.RhythmicParameters()
    assert p.alpha_z == 25.0 and math.isnan(p.beta_z) and p.beta == pytest.approx(25.0 / 4)
    assert math.isnan(p.basis_width) and p.width == pytest.approx(2.5 * 50)
    p = dm.RhythmicParameters(n_basis=20, basis_width=30.0, substeps=2, retarget_gain=4.0)
    assert p.width == 30.0 and "n_basis=20" in repr(p)
    with pytest.raises(ValueError, match="n_basis"):
        dm.RhythmicParameters(n_basis=1)
    with pytest.raises(ValueError, match="basis_width"):
        dm.RhythmicParameters(basis_width=-1.0)
    p.retarget_gain = 0.0
    with pytest.raises(ValueError, match="retarget_gain"):
        p.validate()


def test_estimate_period_of_a_sine() -> None:
    t, y = sine_demo()
    estimate = dm.estimate_period(t, y)
    assert abs(estimate.period - PERIOD) < 1e-3 * PERIOD
    assert 0.9 < estimate.correlation <= 1.0
    with pytest.raises(ValueError, match="does not move"):
        dm.estimate_period(t, np.ones_like(y))


def test_learned_sine_is_reproduced_and_repeats() -> None:
    t, y = sine_demo()
    dmp = dm.RhythmicDmp(dm.RhythmicParameters(n_basis=50), t, y, period=PERIOD)
    assert dmp.dimensions == 2 and not dmp.period_estimated
    assert dmp.period == PERIOD and dmp.tau == pytest.approx(PERIOD / (2 * np.pi))
    assert dmp.weights.shape == (50, 2) and dmp.centers.shape == (50,)
    np.testing.assert_allclose(dmp.demo_anchor, [0.5, -0.2], atol=1e-4)
    np.testing.assert_array_equal(dmp.demo_start, y[0])
    assert dmp.forcing(0.3).shape == (2,)
    r = dm.RhythmicDmpRollout(dmp)
    assert r.period == pytest.approx(PERIOD)
    out = r.run(0.001, 4500)  # three periods, the demonstration's times
    assert out["t"].shape == (4501,) and out["y"].shape == (4501, 2)
    assert out["dy"].shape == (4501, 2) and out["phase"].shape == (4501,)
    assert np.all((out["phase"] >= 0.0) & (out["phase"] < 2 * np.pi))
    error = np.max(np.linalg.norm(out["y"] - y, axis=1))
    assert error < 2e-4, error  # of an oscillation 0.1 wide (4.5e-5 measured)
    assert r.cycles == pytest.approx(3.0)

    estimated = dm.RhythmicDmp(dm.RhythmicParameters(n_basis=50), t, y)
    assert estimated.period_estimated and abs(estimated.period - PERIOD) < 1e-3 * PERIOD


def test_run_equals_stepping() -> None:
    t, y = sine_demo()
    dmp = dm.RhythmicDmp(dm.RhythmicParameters(n_basis=30, substeps=2), t, y, period=PERIOD)
    obstacle = dm.Obstacle([0.6, -0.15], radius=0.01)

    def configured() -> dm.RhythmicDmpRollout:
        r = dm.RhythmicDmpRollout(dmp, time_scale=1.2)
        r.set_anchor([0.55, -0.1])
        r.set_amplitude(1.3)
        return r

    stepped = configured()
    rows, phases = [stepped.position], [stepped.phase]
    for _ in range(2000):
        c = dm.obstacle_coupling([obstacle], stepped.position, stepped.velocity)
        stepped.step(0.001, c)
        rows.append(stepped.position)
        phases.append(stepped.phase)
    out = configured().run(0.001, 2000, [obstacle])
    np.testing.assert_array_equal(np.array(rows), out["y"])
    np.testing.assert_array_equal(np.array(phases), out["phase"])
    np.testing.assert_array_equal(stepped.velocity, out["dy"][-1])
    assert stepped.time == pytest.approx(2.0)


def test_anchor_amplitude_and_time_scale_changes() -> None:
    t, y = sine_demo()
    dmp = dm.RhythmicDmp(dm.RhythmicParameters(n_basis=30), t, y, period=PERIOD)
    r = dm.RhythmicDmpRollout(dmp, time_scale=2.0)
    assert r.tau == pytest.approx(2.0 * dmp.tau) and r.period == pytest.approx(2.0 * PERIOD)
    r.set_anchor([1.0, 0.0])
    r.set_amplitude([2.0, 0.5])
    np.testing.assert_array_equal(r.anchor_target, [1.0, 0.0])
    np.testing.assert_array_equal(r.amplitude_target, [2.0, 0.5])
    np.testing.assert_array_equal(r.amplitude, [1.0, 1.0])  # filtered: moves during the rollout
    r.set_time_scale(1.0)
    out = r.run(0.001, 10 * 1500)  # 10 periods
    np.testing.assert_allclose(r.anchor, [1.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(r.amplitude, [2.0, 0.5], atol=1e-9)
    last = out["y"][-1500:]  # the last period oscillates about the new anchor, scaled
    np.testing.assert_allclose(last.mean(axis=0), [1.0, 0.0], atol=2e-3)
    width = last.max(axis=0) - last.min(axis=0)
    demo_width = y.max(axis=0) - y.min(axis=0)
    np.testing.assert_allclose(width / demo_width, [2.0, 0.5], rtol=0.02)
    r.reset(y[0], [0.0, 0.0], phi=1.0)
    assert r.time == 0.0 and r.cycles == 0.0 and r.phase == 1.0
    r.step(0.001, np.zeros(2))
    assert np.all(np.isfinite(r.velocity)) and r.acceleration.shape == (2,)


def test_bad_arguments_raise_value_error_naming_them() -> None:
    t, y = sine_demo()
    p = dm.RhythmicParameters(n_basis=10)
    dmp = dm.RhythmicDmp(p, t, y, period=PERIOD)
    r = dm.RhythmicDmpRollout(dmp)
    with pytest.raises(ValueError, match="dt = -1"):
        r.step(-1.0)
    with pytest.raises(ValueError, match="dt = nan"):
        r.run(math.nan, 10)
    with pytest.raises(ValueError, match="steps"):
        r.run(0.001, 0)
    with pytest.raises(ValueError, match="time_scale"):
        r.set_time_scale(0.0)
    with pytest.raises(ValueError, match="time_scale"):
        dm.RhythmicDmpRollout(dmp, time_scale=-1.0)
    with pytest.raises(ValueError, match="anchor: expected finite"):
        r.set_anchor([math.nan, 0.0])
    with pytest.raises(ValueError, match=r"anchor: expected shape \(D,\), got shape \(3,\)"):
        r.set_anchor([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="amplitude = -1"):
        r.set_amplitude(-1.0)
    with pytest.raises(ValueError, match="amplitude: expected values >= 0"):
        r.set_amplitude([1.0, -0.5])
    with pytest.raises(ValueError, match="phi = inf"):
        r.reset(y[0], [0.0, 0.0], phi=math.inf)
    with pytest.raises(ValueError, match="coupling"):
        r.step(0.001, [math.inf, 0.0])
    with pytest.raises(ValueError, match="period"):
        dm.RhythmicDmp(p, t, y, period=2.0 * t[-1])  # longer than the demonstration
    with pytest.raises(ValueError, match="period"):
        dm.RhythmicDmp(p, t, y, period=-1.0)
    with pytest.raises(ValueError, match=r"y: expected shape \(T, D\)"):
        dm.RhythmicDmp(p, t, y[1:], period=PERIOD)
    with pytest.raises(ValueError, match="dtype float32"):
        dm.estimate_period(t, y.astype(np.float32))
