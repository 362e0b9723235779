# SPDX-License-Identifier: BSD-3-Clause
"""load_experiment's obstacles of every shape (issue 18): the library's reader of `obstacles:`
gives Obstacle objects with the shape, its rotation from rpy (R = Rz(yaw) Ry(pitch) Rx(roll)),
half_extents, half_length and the normalised normal; a key of another shape is the reader's
ValueError (file, key, value, expectation)."""

import math
from pathlib import Path

import numpy as np
import pytest

import dmpfield as dm

pytestmark = pytest.mark.skipif(not dm.HAS_CONFIG, reason="built without yaml-cpp")

DEMO = (
    "demo: {type: min_accel, start: [0.3, -0.4, 0.5], goal: [0.6, 0, 0.55], duration: 2,"
    " dt: 0.01}\n"
)


def experiment(tmp_path: Path, obstacles: str) -> dict:
    path = tmp_path / "x.yaml"
    path.write_text(DEMO + "obstacles:\n" + obstacles)
    return dm.load_experiment(str(path))


def rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = (f(a) for a in (roll, pitch, yaw) for f in (math.cos, math.sin))
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def test_every_shape_is_read(tmp_path: Path) -> None:
    obstacles = experiment(
        tmp_path,
        "  - {position: [0.5, 0, 0.5], radius: 0.05}\n"
        "  - {shape: box, position: [0.45, -0.25, 0.3], half_extents: [0.06, 0.06, 0.3],"
        " rpy: [0.3, -0.2, 1.1]}\n"
        "  - {shape: capsule, position: [-0.1, -1, 0.7], radius: 0.05, half_length: 0.15,"
        " rpy: [1.5707963267948966, 0, 0]}\n"
        "  - {shape: plane, position: [0, 0, 0], normal: [0, 0, 3]}\n",
    )["obstacles"]
    assert [o.shape for o in obstacles] == [
        dm.ShapeKind.sphere,
        dm.ShapeKind.box,
        dm.ShapeKind.capsule,
        dm.ShapeKind.plane,
    ]
    box, capsule, plane = obstacles[1:]
    np.testing.assert_allclose(box.half_extents, [0.06, 0.06, 0.3], rtol=0, atol=0)
    np.testing.assert_allclose(box.rotation, rotation(0.3, -0.2, 1.1), rtol=0, atol=1e-12)
    assert capsule.half_length == 0.15 and capsule.radius == 0.05
    # Rx(90 degrees): the capsule's axis, its local z, along the world's -y.
    np.testing.assert_allclose(np.asarray(capsule.rotation)[:, 2], [0, -1, 0], atol=1e-12)
    np.testing.assert_allclose(plane.normal, [0, 0, 1], rtol=0, atol=1e-15)
    # The distances are the solids': 0.25 m above the table, 0.1 m beyond the capsule's end.
    assert plane.surface_distance([0.4, -0.3, 0.25]) == pytest.approx(0.25, abs=1e-12)
    assert capsule.surface_distance([-0.1, -1.3, 0.7]) == pytest.approx(0.1, abs=1e-12)


def test_a_key_of_another_shape_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError) as error:
        experiment(
            tmp_path,
            "  - {shape: box, position: [0.5, 0, 0.5], half_extents: [0.1, 0.1, 0.1],"
            " normal: [0, 0, 1]}\n",
        )
    assert str(error.value) == (
        f"{tmp_path / 'x.yaml'}: obstacles[0].normal = [0, 0, 1]: expected no normal with"
        " shape: box (a key of shape: plane)"
    )
