"""The `obstacles:` list of an experiment YAML file (config/README.md "obstacles"), read without
PyYAML. Reads the subset the configurations use:

    obstacles:
      - {position: [-0.5, 0], radius: 0.0, field: dynamic, lambda: 10, beta: 2}
      - position: [0, 0, 1]        # a block map whose values are scalars or flow lists
        velocity: [0.1, 0, 0]
    obstacles: [{position: [0, 0]}] # or one flow list

Flow maps and lists may continue over several lines; `#` starts a comment. The rest of the file
is not read. Only `position`, `velocity` and `radius` are kept; the other keys are not checked
(dmp-rollout validates the file).
"""

import re
from dataclasses import dataclass
from pathlib import Path

from plotting.common import PlotError, require_file


@dataclass(frozen=True)
class ConfigObstacle:
    """One obstacle of the file: centre at t = 0, constant velocity, sphere radius (0: a point)."""

    position: tuple[float, ...]
    velocity: tuple[float, ...]
    radius: float


_PUNCTUATION = "{}[],:"
_TOP_LEVEL_KEY = re.compile(r"^([A-Za-z_][\w-]*)\s*:(.*)$")


def read_config_obstacles(path: Path) -> list[ConfigObstacle]:
    """The obstacles of the experiment file `path`, in the order of its list (empty without one).

    Raises PlotError naming the file, the line and the problem on anything it cannot read.
    """
    require_file(path, "config")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise PlotError(f"config {path}: cannot read it: {error}") from error
    lines = [_strip_comment(line) for line in text.splitlines()]
    for index, line in enumerate(lines):
        match = _TOP_LEVEL_KEY.match(line)
        if match and match.group(1) == "obstacles":
            entries = _read_obstacles_section(path, lines, index, match.group(2).strip())
            return [_to_obstacle(path, i, line, entry) for i, (line, entry) in enumerate(entries)]
    return []


def _strip_comment(line: str) -> str:
    """The line without its comment (from a `#` at the start or after a blank), right-stripped."""
    match = re.search(r"(^|\s)#", line)
    return (line[: match.start()] if match else line).rstrip()


def _read_obstacles_section(
    path: Path, lines: list[str], index: int, rest: str
) -> list[tuple[int, object]]:
    """The entries of the section whose key is on line `index` (0-based), with their lines."""
    if rest:
        value, _ = _read_flow(path, lines, index, rest)
        if not isinstance(value, list):
            raise PlotError(f"{path}:{index + 1}: obstacles: expected a list")
        return [(index + 1, entry) for entry in value]
    entries: list[tuple[int, object]] = []
    i = index + 1
    while i < len(lines):
        line = lines[i]
        stripped = line.strip()
        if not stripped:
            i += 1
            continue
        indent = len(line) - len(line.lstrip())
        if indent == 0 and not stripped.startswith("-"):
            break
        if stripped != "-" and not stripped.startswith("- "):
            raise PlotError(
                f"{path}:{i + 1}: obstacles: expected a list item '- ...', got '{stripped}'"
            )
        item = stripped[1:].strip()
        entry_line = i + 1
        if item.startswith("{"):
            entry, i = _read_flow(path, lines, i, item)
        else:
            entry, i = _read_block_map(path, lines, i, indent, item)
        entries.append((entry_line, entry))
    return entries


def _read_block_map(
    path: Path, lines: list[str], i: int, dash_indent: int, first: str
) -> tuple[dict, int]:
    """A block map item starting after the dash of line `i` with `first`; continues on the lines
    indented deeper than the dash. Returns the map and the index of the line after it."""
    entry: dict = {}
    text, line_index = first, i
    while True:
        if text:
            key, separator, value = text.partition(":")
            if not separator or not key.strip():
                raise PlotError(
                    f"{path}:{line_index + 1}: obstacles: expected 'key: value', got '{text}'"
                )
            if not value.strip():
                raise PlotError(
                    f"{path}:{line_index + 1}: obstacles: {key.strip()}: nested blocks are not "
                    "read (write the value on the same line, e.g. [0, 0, 1])"
                )
            entry[key.strip()], line_index = _read_flow(path, lines, line_index, value.strip())
        else:
            line_index += 1
        while line_index < len(lines) and not lines[line_index].strip():
            line_index += 1
        if line_index >= len(lines):
            return entry, line_index
        line = lines[line_index]
        if len(line) - len(line.lstrip()) <= dash_indent:
            return entry, line_index
        text = line.strip()


def _read_flow(path: Path, lines: list[str], i: int, text: str) -> tuple[object, int]:
    """A flow value (scalar, [list] or {map}) starting with `text` on line `i`, continued on the
    following lines while its brackets are open. Returns it and the index of the line after it."""
    first_line = i
    tokens = _tokens(text)
    while _depth(tokens) > 0:
        i += 1
        if i >= len(lines):
            raise PlotError(f"{path}:{first_line + 1}: obstacles: unclosed '[' or '{{'")
        tokens += _tokens(lines[i])
    parser = _FlowParser(tokens, f"{path}:{first_line + 1}")
    value = parser.value()
    if not parser.done():
        raise PlotError(f"{path}:{first_line + 1}: obstacles: unexpected text after a value")
    return value, i + 1


def _tokens(text: str) -> list[str]:
    """Splits flow YAML into punctuation tokens and stripped scalars (quotes kept)."""
    tokens: list[str] = []
    scalar = ""
    quote = ""
    for char in text:
        if quote:
            scalar += char
            quote = "" if char == quote else quote
        elif char in "'\"":
            scalar += char
            quote = char
        elif char in _PUNCTUATION:
            if scalar.strip():
                tokens.append(scalar.strip())
            scalar = ""
            tokens.append(char)
        else:
            scalar += char
    if scalar.strip():
        tokens.append(scalar.strip())
    return tokens


def _depth(tokens: list[str]) -> int:
    """Open brackets left at the end of `tokens`."""
    return sum(1 for t in tokens if t in "[{") - sum(1 for t in tokens if t in "]}")


class _FlowParser:
    """Recursive descent over the tokens of one flow value."""

    def __init__(self, tokens: list[str], where: str) -> None:
        self._tokens = tokens
        self._next = 0
        self._where = where

    def done(self) -> bool:
        return self._next == len(self._tokens)

    def value(self) -> object:
        token = self._take()
        if token == "{":
            return self._sequence("}", self._pair, {})
        if token == "[":
            return self._sequence("]", self.value, [])
        if token in _PUNCTUATION:
            raise self._error(f"unexpected '{token}'")
        return _scalar(token)

    def _pair(self) -> tuple[object, object]:
        key = self.value()
        if self._take() != ":":
            raise self._error(f"expected ':' after the key '{key}'")
        return key, self.value()

    def _sequence(self, close: str, item, result):
        while self._peek() != close:
            element = item()
            if isinstance(result, dict):
                result[element[0]] = element[1]
            else:
                result.append(element)
            if self._peek() == ",":
                self._take()
            elif self._peek() != close:
                raise self._error(f"expected ',' or '{close}'")
        self._take()
        return result

    def _peek(self) -> str:
        if self.done():
            raise self._error("unexpected end of the value")
        return self._tokens[self._next]

    def _take(self) -> str:
        token = self._peek()
        self._next += 1
        return token

    def _error(self, message: str) -> PlotError:
        return PlotError(f"{self._where}: obstacles: {message}")


def _scalar(token: str) -> object:
    """A number when the token is one, else the string without its quotes."""
    if len(token) >= 2 and token[0] == token[-1] and token[0] in "'\"":
        return token[1:-1]
    try:
        return float(token)
    except ValueError:
        return token


def _to_obstacle(path: Path, index: int, line: int, entry: object) -> ConfigObstacle:
    """Checks the entry `obstacles[index]` (on `line`) and keeps its geometry."""
    where = f"{path}:{line}: obstacles[{index}]"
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
    if not isinstance(radius, float) or not radius >= 0.0:
        raise PlotError(f"{where}.radius = {radius}: expected a number >= 0")
    return ConfigObstacle(position, velocity, radius)


def _numbers(where: str, key: str, value: object) -> tuple[float, ...]:
    """The value as a non-empty tuple of numbers, or PlotError naming `where`.`key`."""
    if not isinstance(value, list) or not value or not all(isinstance(v, float) for v in value):
        raise PlotError(f"{where}.{key} = {value}: expected a list of numbers")
    return tuple(value)
