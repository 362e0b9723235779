# SPDX-License-Identifier: BSD-3-Clause
"""Obstacles and every field and coupling method, the summed coupling, distances, and the stall
outcome (ProgressMonitor): properties that could fail (C = -grad U by finite differences, the
avoided obstacle, the detected stall), and the refusals of bad parameters."""

import math

import numpy as np
import pytest

import dmpfield as dm

FIELDS = [
    dm.FieldType.static,
    dm.FieldType.dynamic,
    dm.FieldType.steering,
    dm.FieldType.volumetric,
    dm.FieldType.modulation,
]


def test_obstacle_parameters_and_validation() -> None:
    o = dm.Obstacle([1.0, 2.0], radius=0.5, field=dm.FieldType.static, eta=2.0, influence=1.5)
    np.testing.assert_array_equal(o.position, [1.0, 2.0])
    np.testing.assert_array_equal(o.velocity, [0.0, 0.0])
    assert o.eta == 2.0 and o.influence == 1.5 and o.is_valid() and "static" in repr(o)
    o2 = dm.Obstacle([0.0, 0.0], **{"lambda": 3.0})
    assert o2.lambda_ == 3.0
    with pytest.raises(ValueError, match="beta"):
        dm.Obstacle([0.0, 0.0], beta=0.5)
    with pytest.raises(ValueError, match="radius"):
        dm.Obstacle([0.0, 0.0], radius=-1.0)
    with pytest.raises(ValueError, match="unknown parameter"):
        dm.Obstacle([0.0, 0.0], bogus=1.0)
    with pytest.raises(ValueError, match=r"position: expected shape \(n,\) with 1 <= n <= 6"):
        dm.Obstacle(np.zeros(7))
    o.gamma = -1.0
    with pytest.raises(ValueError, match="gamma"):
        o.validate()
    with pytest.raises(ValueError, match="gamma"):
        o.coupling([0.0, 0.0], [1.0, 0.0])
    e = dm.Obstacle([0.0, 0.0, 0.0], field=dm.FieldType.volumetric, semi_axes=[0.3, 0.2, 0.1])
    np.testing.assert_array_equal(e.semi_axes, [0.3, 0.2, 0.1])
    assert dm.volumetric_isopotential(e, [0.3, 0.0, 0.0]) == pytest.approx(0.0, abs=1e-12)
    assert dm.volumetric_isopotential(e, [0.0, 0.0, 0.0]) == pytest.approx(-1.0)
    m = dm.Obstacle([0.0, 0.0], velocity=[1.0, 0.0])
    m.advance(0.5)
    np.testing.assert_array_equal(m.position, [0.5, 0.0])


def test_static_and_dynamic_coupling_are_minus_the_gradient() -> None:
    x = np.array([0.4, 0.3])
    v = np.array([-1.0, -0.5])
    for field in (dm.FieldType.static, dm.FieldType.dynamic, dm.FieldType.volumetric):
        o = dm.Obstacle([0.0, 0.0], radius=0.1, field=field, influence=1.0)
        c = o.coupling(x, v)
        h = 1e-6
        grad = np.array(
            [(o.potential(x + h * e, v) - o.potential(x - h * e, v)) / (2 * h) for e in np.eye(2)]
        )
        np.testing.assert_allclose(c, -grad, rtol=1e-5, atol=1e-8)
        assert np.dot(c, x) > 0.0  # pushes away from the obstacle


def test_every_method_turns_a_head_on_rollout_away() -> None:
    t = np.linspace(0.0, 2.0, 2001)
    y = np.stack([t, 0.0 * t], axis=1)  # a straight line through the obstacle
    dmp = dm.DiscreteDmp(dm.DmpParameters(alpha_z=50.0, n_basis=50), t, y)
    free = dm.DiscreteDmpRollout(dmp).run(0.001, 2000)["y"]
    for field in FIELDS:
        o = dm.Obstacle([1.0, 0.02], radius=0.1, field=field, influence=0.5, modulation_tau=2.0)
        out = dm.DiscreteDmpRollout(dmp).run(0.001, 2000, [o])["y"]
        clear = min(o.surface_distance(p) for p in out)
        assert clear > min(o.surface_distance(p) for p in free), field
        assert np.all(np.isfinite(out)), field


def test_summed_coupling_and_distances() -> None:
    a = dm.Obstacle([1.0, 0.0], radius=0.2)
    b = dm.Obstacle([-1.0, 0.0], radius=0.1, field=dm.FieldType.steering)
    x, v = np.array([0.5, 0.1]), np.array([1.0, 0.0])
    np.testing.assert_allclose(
        dm.obstacle_coupling([a, b], x, v), a.coupling(x, v) + b.coupling(x, v), rtol=1e-15
    )
    np.testing.assert_array_equal(dm.obstacle_coupling([], x, v), [0.0, 0.0])
    assert dm.nearest_obstacle([a, b], x) == 0 and dm.nearest_obstacle([], x) == -1
    assert dm.min_surface_distance([a, b], x) == pytest.approx(np.hypot(0.5, 0.1) - 0.2)
    assert dm.min_surface_distance([], x) == math.inf
    assert a.surface_distance([1.0, 0.0]) == pytest.approx(-0.2)
    e = dm.head_on_escape([1.0, 0.0])
    assert np.dot(e, [1.0, 0.0]) == pytest.approx(0.0) and np.linalg.norm(e) == pytest.approx(1)
    with pytest.raises(ValueError, match=r"obstacles\[0\].position: expected 3 entries"):
        dm.obstacle_coupling([a], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"v: expected shape \(n,\), as x, got shape \(3,\)"):
        dm.obstacle_coupling([a], x, [0.0, 0.0, 0.0])


def test_progress_monitor_reports_a_stall_a_collision_and_a_reach() -> None:
    settings = dm.ProgressSettings(stall_speed=0.01, stall_time=0.5, goal_tolerance=0.01)
    with pytest.raises(ValueError, match="stall_time"):
        dm.ProgressSettings(stall_time=0.0)
    stuck = dm.ProgressMonitor(settings, 2)
    for k in range(1001):
        stuck.update(k * 0.001, [0.0, 0.0], [1.0, 0.0])
    report = stuck.report()
    assert stuck.stalled and report.outcome == dm.Outcome.stalled
    assert report.goal_distance == pytest.approx(1.0) and report.position.shape == (2,)
    stuck.restart()
    assert not stuck.stalled

    o = dm.Obstacle([0.5, 0.0], radius=0.1)
    hit = dm.ProgressMonitor(settings, 2)
    for k in range(101):
        hit.update(k * 0.01, [k * 0.01, 0.0], [1.0, 0.0], [o])
    assert hit.report().outcome == dm.Outcome.collided and hit.report().obstacle == 0

    reached = dm.ProgressMonitor(settings, 2)
    reached.update(0.0, [1.0, 0.0], [1.0, 0.0])
    assert reached.report().outcome == dm.Outcome.reached
    with pytest.raises(ValueError, match="dimension"):
        dm.ProgressMonitor(settings, 0)
    with pytest.raises(ValueError, match=r"goal: expected shape \(D,\), as y"):
        reached.update(0.1, [1.0, 0.0], [1.0])


def test_run_with_a_monitor_reports_the_outcome() -> None:
    t = np.linspace(0.0, 1.0, 1001)
    y = np.stack([t, 0.0 * t], axis=1)
    dmp = dm.DiscreteDmp(dm.DmpParameters(alpha_z=50.0, n_basis=30), t, y)
    monitor = dm.ProgressMonitor(dm.ProgressSettings(0.02, 0.1, 0.01), 2)
    dm.DiscreteDmpRollout(dmp).run(0.001, 10000, monitor=monitor)
    assert monitor.report().outcome == dm.Outcome.reached
    blocked = dm.ProgressMonitor(dm.ProgressSettings(0.02, 0.1, 0.01), 2)
    on_goal = dm.Obstacle([1.0, 0.0], radius=0.1)
    dm.DiscreteDmpRollout(dmp).run(0.001, 100, [on_goal], blocked)
    assert blocked.report().goal_blocked


def test_every_parameter_is_read_back_and_acts() -> None:
    # Each gain set on an Obstacle reads back, and changing it changes the coupling of its method.
    x = np.array([-0.4, 0.05])
    v = np.array([1.0, 0.0])
    cases = {
        dm.FieldType.static: {"eta": 2.0, "influence": 0.8},
        dm.FieldType.steering: {"gamma": 500.0, "steering_beta": 3.0, "steering_decay": 1.0},
        dm.FieldType.volumetric: {
            "volumetric_lambda": 3.0,
            "volumetric_beta": 3.0,
            "volumetric_eta": 2.0,
            "volumetric_gain": 1.0,
            "volumetric_decay": 2.0,
        },
        dm.FieldType.modulation: {
            "modulation_gain": 100.0,
            "modulation_tau": 2.0,
            "modulation_reach": 1.5,
        },
    }
    for field, gains in cases.items():
        base = dm.Obstacle(np.zeros(2), radius=0.2, field=field)
        if field == dm.FieldType.volumetric:
            base.volumetric_gain = 0.5
        reference = base.coupling(x, v)
        for name, value in gains.items():
            o = dm.Obstacle(np.zeros(2), radius=0.2, field=field)
            if field == dm.FieldType.volumetric and name != "volumetric_gain":
                o.volumetric_gain = 0.5
            setattr(o, name, value)
            assert getattr(o, name) == value
            assert not np.allclose(o.coupling(x, v), reference), (field, name)
    # min_distance acts where the surface distance is below it (the saturated region).
    near = np.array([-0.2015, 0.0])
    o = dm.Obstacle(np.zeros(2), radius=0.2, field=dm.FieldType.static)
    reference = o.coupling(near, v)
    o.min_distance = 2e-3
    assert o.min_distance == 2e-3
    assert not np.allclose(o.coupling(near, v), reference)


def rotation_rpy(r: float, p: float, y: float) -> np.ndarray:
    """URDF roll-pitch-yaw: Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ ry @ rx


def test_shape_keywords_and_their_checks() -> None:
    rpy = (0.3, -0.2, 0.7)
    box = dm.Obstacle([0.1, 0.0, 0.2], shape="box", half_extents=[0.1, 0.2, 0.3], rpy=rpy)
    assert box.shape == dm.ShapeKind.box and "box" in repr(box)
    np.testing.assert_allclose(box.rotation, rotation_rpy(*rpy), atol=1e-15)
    np.testing.assert_array_equal(box.half_extents, [0.1, 0.2, 0.3])
    same = dm.Obstacle(
        [0.1, 0.0, 0.2], shape=dm.ShapeKind.box, half_extents=[0.1, 0.2, 0.3], rotation=box.rotation
    )
    x = np.array([0.5, -0.3, 0.4])
    assert same.surface_distance(x) == box.surface_distance(x)
    # A point 0.05 m out along the box's local x from its face: the distance is 0.05 m.
    out = box.position + box.rotation @ np.array([0.15, 0.05, -0.1])
    assert box.surface_distance(out) == pytest.approx(0.05, abs=1e-12)
    capsule = dm.Obstacle([0.0, 0.0, 0.0], radius=0.05, shape="capsule", half_length=0.2)
    assert capsule.half_length == 0.2
    assert capsule.surface_distance([0.3, 0.0, 0.1]) == pytest.approx(0.25)
    assert capsule.surface_distance([0.0, 0.0, 0.5]) == pytest.approx(0.25)
    plane = dm.Obstacle([0.0, 0.0, 0.1], shape="plane", normal=[0.0, 0.0, 1.0], radius=0.02)
    np.testing.assert_array_equal(plane.normal, [0.0, 0.0, 1.0])
    assert plane.surface_distance([3.0, -2.0, 0.5]) == pytest.approx(0.38)
    assert dm.nearest_obstacle([box, plane], [3.0, 0.0, 0.15]) == 1
    with pytest.raises(ValueError, match="shape = 'cone'"):
        dm.Obstacle([0.0, 0.0, 0.0], shape="cone")
    with pytest.raises(ValueError, match="rotation and rpy"):
        dm.Obstacle([0, 0, 0], shape="box", half_extents=[1, 1, 1], rpy=rpy, rotation=np.eye(3))
    with pytest.raises(ValueError, match="shape"):
        dm.Obstacle([0.0, 0.0], shape="box", half_extents=[0.1, 0.1, 0.1])  # shapes are 3-D
    with pytest.raises(ValueError, match="half_extents > 0"):
        dm.Obstacle([0.0, 0.0, 0.0], shape="box")
    with pytest.raises(ValueError, match="unit normal"):
        dm.Obstacle([0.0, 0.0, 0.0], shape="plane", normal=[0.0, 0.0, 2.0])
    with pytest.raises(ValueError, match="orthonormal"):
        dm.Obstacle([0, 0, 0], shape="box", half_extents=[1, 1, 1], rotation=2 * np.eye(3))
    with pytest.raises(ValueError, match=r"half_extents: expected shape \(3,\)"):
        dm.Obstacle([0.0, 0.0, 0.0], shape="box", half_extents=[0.1, 0.1])


def test_shaped_gradient_fields_are_minus_the_gradient_and_push_out() -> None:
    rng = np.random.default_rng(18)
    shapes = [
        {"shape": "box", "half_extents": [0.1, 0.2, 0.15], "rpy": [0.2, 0.4, -0.3]},
        {"shape": "box", "half_extents": [0.1, 0.2, 0.15], "rpy": [0.2, 0.4, -0.3], "radius": 0.05},
        {"shape": "capsule", "radius": 0.08, "half_length": 0.2, "rpy": [0.5, 0.0, 1.0]},
        {"shape": "plane", "normal": [0.0, 0.6, 0.8], "radius": 0.03},
    ]
    checked = 0
    for keywords in shapes:
        for field in (dm.FieldType.static, dm.FieldType.dynamic, dm.FieldType.volumetric):
            o = dm.Obstacle([0.0, 0.1, 0.0], field=field, influence=1.5, **keywords)
            for _ in range(20):
                x = rng.uniform(-0.6, 0.6, 3)
                v = rng.uniform(-1.0, 1.0, 3)
                if o.surface_distance(x) < 0.02 or dm.volumetric_isopotential(o, x) < 0.05:
                    continue
                c = o.coupling(x, v)
                h = 1e-6
                grad = np.array(
                    [
                        (o.potential(x + h * e, v) - o.potential(x - h * e, v)) / (2 * h)
                        for e in np.eye(3)
                    ]
                )
                # Away from the region boundaries C = -grad U; a straddled boundary is rare.
                if np.linalg.norm(c) > 1e-9 and np.linalg.norm(c + grad) < 1e-5 * np.linalg.norm(c):
                    checked += 1
                # Outward: along the surface normal (the distance's gradient).
                n = np.array(
                    [
                        (o.surface_distance(x + h * e) - o.surface_distance(x - h * e)) / (2 * h)
                        for e in np.eye(3)
                    ]
                )
                assert np.dot(c, n) >= -1e-9 * (1.0 + np.linalg.norm(c)), (keywords, field)
    assert checked > 100
    box = dm.Obstacle([0.0, 0.0, 0.0], shape="box", half_extents=[0.1, 0.2, 0.3])
    assert dm.modulation_gamma(box, [0.3, 0.0, 0.0]) == pytest.approx(1.0 + 0.2 / 0.1)
    assert dm.volumetric_isopotential(
        box, 3 ** (1 / 8) * np.array([0.1, 0.0, 0.0])
    ) == pytest.approx(0.0)


def test_a_rollout_at_a_box_face_never_enters_it() -> None:
    t = np.linspace(0.0, 1.5, 1501)
    s = (10 * (t / 1.5) ** 3 - 15 * (t / 1.5) ** 4 + 6 * (t / 1.5) ** 5)[:, None]
    y = np.array([-0.6, 0.03, 0.02]) + s * np.array([1.2, 0.0, 0.0])  # through the box
    dmp = dm.DiscreteDmp(dm.DmpParameters(alpha_z=50.0, n_basis=50), t, y)
    box = {"shape": "box", "half_extents": [0.1, 0.2, 0.15], "rpy": [0.3, 0.0, 0.0]}
    free = dm.DiscreteDmpRollout(dmp).run(0.001, 2000)["y"]
    o = dm.Obstacle([0.0, 0.0, 0.0], **box)
    assert min(o.surface_distance(p) for p in free) < -0.05  # the free run goes through
    for field in (dm.FieldType.static, dm.FieldType.dynamic, dm.FieldType.volumetric):
        o = dm.Obstacle([0.0, 0.0, 0.0], field=field, **box)
        out = dm.DiscreteDmpRollout(dmp).run(0.001, 2000, [o])["y"]
        assert np.all(np.isfinite(out)) and min(o.surface_distance(p) for p in out) > 0.0, field
