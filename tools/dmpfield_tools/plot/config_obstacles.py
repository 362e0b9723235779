# SPDX-License-Identifier: BSD-3-Clause
"""The `obstacles:` list of an experiment YAML file (config/README.md "obstacles"), read with
PyYAML. Kept: `position`, `velocity`, `radius` and the solid (`shape: sphere | box | capsule |
plane`, default sphere; `half_extents: [a, b, c]` of a box, `half_length` of a capsule, `rpy: [r,
p, y]` of a box or capsule, R = Rz(y) Ry(p) Rx(r) in rad, `normal: [nx, ny, nz]` of a plane, whose
`position` is a point on it). A shape key is checked (a bad value, or a key of another shape, is
an error naming the file, the key, the value and what was expected); the other keys are not
(dmp-rollout validates the file).
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from dmpfield_tools.plot.common import PlotError, require_file
from dmpfield_tools.plot.shapes import KINDS, Solid, rpy_matrix

# The keys each shape takes besides position, velocity and radius.
_SHAPE_KEYS = {
    "sphere": (),
    "box": ("half_extents", "rpy"),
    "capsule": ("half_length", "rpy"),
    "plane": ("normal",),
}


@dataclass(frozen=True)
class ConfigObstacle:
    """One obstacle of the file: centre at t = 0, constant velocity, radius (a sphere's, 0: a
    point; a capsule's; a box's rounding; a plane's offset) and its solid (centre at t = 0)."""

    position: tuple[float, ...]
    velocity: tuple[float, ...]
    radius: float
    solid: Solid


def read_config_obstacles(path: Path) -> list[ConfigObstacle]:
    """The obstacles of the experiment file `path`, in the order of its list (empty without one).

    Raises PlotError naming the file (and the line, for a YAML error) on anything it cannot read.
    """
    require_file(path, "config")
    try:
        document = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as error:
        raise PlotError(f"config {path}: cannot read it: {error}") from error
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        line = f":{mark.line + 1}" if mark is not None else ""
        problem = getattr(error, "problem", None) or error
        raise PlotError(f"{path}{line}: YAML error: {problem}") from error
    if document is None:
        return []
    if not isinstance(document, dict):
        raise PlotError(f"{path}: expected a map of sections at the top level")
    entries = document.get("obstacles")
    if entries is None:
        return []
    if not isinstance(entries, list):
        raise PlotError(f"{path}: obstacles: expected a list of maps")
    return [_to_obstacle(path, index, entry) for index, entry in enumerate(entries)]


def _to_obstacle(path: Path, index: int, entry: object) -> ConfigObstacle:
    """Checks the entry `obstacles[index]` and keeps its geometry."""
    where = f"{path}: obstacles[{index}]"
    if not isinstance(entry, dict):
        raise PlotError(f"{where}: expected a map like {{position: [0, 0], radius: 0.1}}")
    if "position" not in entry:
        raise PlotError(f"{where}.position: missing")
    position = _numbers(where, "position", entry["position"])
    velocity = _numbers(where, "velocity", entry.get("velocity", [0.0] * len(position)))
    if len(velocity) != len(position):
        raise PlotError(
            f"{where}.velocity has {len(velocity)} numbers: expected {len(position)} (as position)"
        )
    radius = entry.get("radius", 0.0)
    if not _is_number(radius) or not radius >= 0.0:
        raise PlotError(f"{where}.radius = {radius}: expected a number >= 0")
    solid = _solid(where, entry, position, float(radius))
    return ConfigObstacle(position, velocity, float(radius), solid)


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and np.isfinite(value)


def _solid(where: str, entry: dict, position: tuple[float, ...], radius: float) -> Solid:
    """The entry's solid; PlotError naming `where`.key, its value and the expectation."""
    kind = entry.get("shape", "sphere")
    if kind not in KINDS:
        raise PlotError(f"{where}.shape = {kind}: expected one of {', '.join(KINDS)}")
    for key in ("half_extents", "half_length", "rpy", "normal"):
        if key in entry and key not in _SHAPE_KEYS[kind]:
            takers = [k for k, keys in _SHAPE_KEYS.items() if key in keys]
            raise PlotError(
                f"{where}.{key} = {entry[key]}: expected only with shape: {' or '.join(takers)} "
                f"(this obstacle's shape is {kind})"
            )
    solid = Solid(kind, np.array(position), radius)
    if kind == "sphere":
        return solid
    if len(position) != 3:
        raise PlotError(
            f"{where}.position = {list(position)}: expected 3 numbers (x, y, z) with shape: {kind}"
        )
    if kind in ("box", "capsule"):
        rpy = _numbers(where, "rpy", entry.get("rpy", [0.0, 0.0, 0.0]))
        if len(rpy) != 3:
            raise PlotError(
                f"{where}.rpy = {list(rpy)}: expected 3 numbers [roll, pitch, yaw] (rad)"
            )
        solid.rotation = rpy_matrix(*rpy)
    if kind == "box":
        if "half_extents" not in entry:
            raise PlotError(f"{where}.half_extents: missing (expected [a, b, c], each > 0, m)")
        half = _numbers(where, "half_extents", entry["half_extents"])
        if len(half) != 3 or not all(h > 0.0 for h in half):
            raise PlotError(
                f"{where}.half_extents = {list(half)}: expected 3 numbers [a, b, c], each > 0 (m)"
            )
        solid.half_extents = np.array(half)
    elif kind == "capsule":
        half_length = entry.get("half_length", 0.0)
        if not _is_number(half_length) or not half_length >= 0.0:
            raise PlotError(f"{where}.half_length = {half_length}: expected a number >= 0 (m)")
        if not radius > 0.0:
            raise PlotError(f"{where}.radius = {radius}: expected a number > 0 with shape: capsule")
        solid.half_length = float(half_length)
    else:
        if "normal" not in entry:
            raise PlotError(f"{where}.normal: missing (expected [nx, ny, nz], not all 0)")
        normal = _numbers(where, "normal", entry["normal"])
        length = float(np.linalg.norm(normal))
        if len(normal) != 3 or not length > 1e-9:
            raise PlotError(
                f"{where}.normal = {list(normal)}: expected 3 numbers [nx, ny, nz], not all 0"
            )
        solid.normal = np.array(normal) / length
    return solid


def _numbers(where: str, key: str, value: object) -> tuple[float, ...]:
    """The value as a non-empty tuple of numbers, or PlotError naming `where`.`key`."""
    if not isinstance(value, list) or not value or not all(_is_number(v) for v in value):
        raise PlotError(f"{where}.{key} = {value}: expected a list of numbers")
    return tuple(float(v) for v in value)
