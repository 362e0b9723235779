# SPDX-License-Identifier: BSD-3-Clause
"""The `obstacles:` list of an experiment YAML file (config/README.md "obstacles"), read with
PyYAML. Only `position`, `velocity` and `radius` are kept; the other keys are not checked
(dmp-rollout validates the file).
"""

from dataclasses import dataclass
from pathlib import Path

import yaml

from dmpfield_tools.plot.common import PlotError, require_file


@dataclass(frozen=True)
class ConfigObstacle:
    """One obstacle of the file: centre at t = 0, constant velocity, sphere radius (0: a point)."""

    position: tuple[float, ...]
    velocity: tuple[float, ...]
    radius: float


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
    if isinstance(radius, bool) or not isinstance(radius, (int, float)) or not radius >= 0.0:
        raise PlotError(f"{where}.radius = {radius}: expected a number >= 0")
    return ConfigObstacle(position, velocity, float(radius))


def _numbers(where: str, key: str, value: object) -> tuple[float, ...]:
    """The value as a non-empty tuple of numbers, or PlotError naming `where`.`key`."""
    if (
        not isinstance(value, list)
        or not value
        or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    ):
        raise PlotError(f"{where}.{key} = {value}: expected a list of numbers")
    return tuple(float(v) for v in value)
