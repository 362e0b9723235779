# SPDX-License-Identifier: BSD-3-Clause
"""The obstacles' solids for tools/plot and tools/view: sphere, box, capsule and plane, each a
core dilated by `radius` (include/dmpfield/EQUATIONS.md, "Shapes"; lcmtypes/obstacle_t.lcm):

  sphere   a point (the centre) and radius; in any dimension (a 2-D rollout's circles)
  box      half_extents about the centre in the frame of `rotation`; radius rounds its edges
  capsule  the segment centre -/+ half_length along rotation's z, radius > 0
  plane    the half-space behind the plane through the centre with the outward unit normal;
           radius moves it out along the normal

What is drawn of them: the outline of the solid's projection onto two world axes (a 2-D panel;
a plane: its trace, the line where it cuts the panel's plane through its point) and a 3-D
wireframe (a box's 12 edges, a capsule's end rings, axis lines and end arcs, a sphere's meridians
and parallels, a plane's square around its point, 2 m x 2 m unless told, and its normal). A
rounded box (radius > 0) is drawn as the box of half_extents + radius that holds it (its
projection outline is exact). Also the signed distance of points to a solid, for the rollout's
clearances (the same formulas as the C++ surface_distance).

Rotations: a message's orientation is a unit quaternion w, x, y, z (all zero: the identity); a
configuration's `rpy: [r, p, y]` is roll about x, pitch about y and yaw about z, in that order
about the fixed axes: R = Rz(y) Ry(p) Rx(r).
"""

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from dmpfield_tools.messages import SHAPE_NAMES

KINDS = SHAPE_NAMES  # obstacle_t.SHAPE_SPHERE .. SHAPE_PLANE
PLANE_SIZE = 2.0  # m, the side of the square that stands for a plane
_CIRCLE = 48  # points of a drawn circle


def quaternion_matrix(wxyz: Sequence[float] | np.ndarray) -> np.ndarray:
    """The rotation of the quaternion w, x, y, z (normalised; all zero: the identity)."""
    q = np.asarray(wxyz, dtype=float)
    norm = np.linalg.norm(q)
    if norm == 0.0:
        return np.eye(3)
    w, x, y, z = q / norm
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), angles in rad."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    Rx = np.array([[1.0, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1.0, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1.0]])
    return Rz @ Ry @ Rx


def plane_rotation(normal: Sequence[float] | np.ndarray) -> np.ndarray:
    """A rotation whose z is the unit `normal` (its x and y span the plane)."""
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    helper = np.eye(3)[int(np.argmin(np.abs(n)))]
    u = np.cross(n, helper)
    u /= np.linalg.norm(u)
    return np.column_stack([u, np.cross(n, u), n])


@dataclass
class Solid:
    """One obstacle's solid; units m, world frame. Shapes other than "sphere" are 3-D."""

    kind: str = "sphere"
    centre: np.ndarray = field(default_factory=lambda: np.zeros(3))
    radius: float = 0.0
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))  # box, capsule
    half_extents: np.ndarray = field(default_factory=lambda: np.zeros(3))  # box
    half_length: float = 0.0  # capsule
    normal: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))  # plane
    semi_axes: np.ndarray | None = None  # sphere: a volumetric field's ellipsoid, world axes

    def moved(self, centre: Sequence[float] | np.ndarray) -> "Solid":
        """The same solid with its centre at `centre` (a moving obstacle at another time)."""
        return Solid(
            self.kind,
            np.asarray(centre, dtype=float),
            self.radius,
            self.rotation,
            self.half_extents,
            self.half_length,
            self.normal,
            self.semi_axes,
        )

    def describe(self) -> str:
        """ "box 0.1 x 0.2 x 0.3", "r = 0.05", ... for a legend."""
        if self.kind == "box":
            size = " x ".join(f"{2 * h:g}" for h in self.half_extents)
            return f"box {size}" + (f", rounded {self.radius:g}" if self.radius > 0 else "")
        if self.kind == "capsule":
            return f"capsule r = {self.radius:g}, length {2 * self.half_length:g}"
        if self.kind == "plane":
            n = ", ".join(f"{v:.3g}" for v in self.normal)
            return f"plane, normal ({n})" + (f", offset {self.radius:g}" if self.radius else "")
        if self.semi_axes is not None:
            return "ellipsoid " + " x ".join(f"{a:g}" for a in self.semi_axes) + " (semi-axes)"
        return "point" if self.radius == 0.0 else f"r = {self.radius:g}"

    def core_points(self) -> np.ndarray:
        """(m, 3) the core's vertices: the centre, a capsule's two ends, a box's 8 corners."""
        c = np.asarray(self.centre, dtype=float)
        if self.kind == "box":
            signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
            return c + (signs * self.half_extents) @ np.asarray(self.rotation).T
        if self.kind == "capsule":
            axis = np.asarray(self.rotation)[:, 2] * self.half_length
            return np.stack([c - axis, c + axis])
        return c[None, :]

    def drawable(self) -> bool:
        """Every number finite and the kind's parameters in range (a box's half-extents > 0, a
        capsule's radius > 0, a plane's normal not zero; radius >= 0): what a log's unchecked
        OBSTACLES entry may not be."""
        numbers = [self.centre, self.rotation, self.half_extents, self.normal, [self.radius]]
        numbers.append([self.half_length] if self.semi_axes is None else self.semi_axes)
        if not all(np.all(np.isfinite(np.asarray(v, dtype=float))) for v in numbers):
            return False
        if self.radius < 0 or self.half_length < 0 or self.kind not in KINDS:
            return False
        if self.kind == "box":
            return bool(np.all(np.asarray(self.half_extents) > 0))
        if self.kind == "capsule":
            return self.radius > 0
        if self.kind == "plane":
            return bool(np.linalg.norm(self.normal) > 0)
        return self.semi_axes is None or bool(np.all(np.asarray(self.semi_axes) > 0))

    def plane_point(self) -> np.ndarray:
        """A plane's point moved out by radius along its normal: a point of its surface."""
        return np.asarray(self.centre, dtype=float) + self.radius * np.asarray(self.normal)


def solid_of_message(entry: object) -> Solid:
    """The solid of an obstacle_t entry (a sender that sets no shape field sends a sphere)."""
    code = int(getattr(entry, "shape", 0))
    kind = KINDS[code] if 0 <= code < len(KINDS) else "sphere"
    solid = Solid(kind, np.array(entry.position, dtype=float), float(entry.radius))
    if kind in ("box", "capsule"):
        solid.rotation = quaternion_matrix(entry.orientation)
    if kind == "box":
        solid.half_extents = np.array(entry.half_extents, dtype=float)
    elif kind == "capsule":
        solid.half_length = float(entry.half_length)
    elif kind == "plane":
        n = np.array(entry.normal, dtype=float)
        solid.normal = n / np.linalg.norm(n) if np.linalg.norm(n) > 0 else n  # zero: undrawable
    elif any(entry.semi_axes):
        solid.semi_axes = np.array(entry.semi_axes, dtype=float)
    return solid


def signed_distance(
    solid: Solid, points: np.ndarray, centres: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """((n,) signed distance, (n, D) nearest surface point) of each row of `points` to the solid,
    its centre at the matching row of `centres` (n, D) when given (a moving obstacle)."""
    x = np.atleast_2d(np.asarray(points, dtype=float))
    c = np.broadcast_to(
        np.asarray(solid.centre if centres is None else centres, dtype=float), x.shape
    )
    r = solid.radius
    if solid.kind == "plane":
        n = np.asarray(solid.normal, dtype=float)
        d = (x - c) @ n - r
        return d, x - d[:, None] * n
    if solid.kind == "box":
        R = np.asarray(solid.rotation, dtype=float)
        q = (x - c) @ R  # local coordinates
        e = np.abs(q) - solid.half_extents
        outside = np.maximum(e, 0.0)
        out_norm = np.linalg.norm(outside, axis=1)
        d = np.where(out_norm > 0, out_norm, np.max(e, axis=1))
        local_n = np.sign(q) * outside
        inside = out_norm == 0
        k = np.argmax(e, axis=1)
        local_n[inside] = 0.0
        local_n[inside, k[inside]] = np.where(q[inside, k[inside]] < 0, -1.0, 1.0)
        local_n /= np.maximum(np.linalg.norm(local_n, axis=1), 1e-300)[:, None]
        n = local_n @ R.T
        d = d - r
        return d, x - d[:, None] * n
    if solid.kind == "capsule":
        axis = np.asarray(solid.rotation, dtype=float)[:, 2]
        s = np.clip((x - c) @ axis, -solid.half_length, solid.half_length)
        core = c + s[:, None] * axis
    else:
        core = c
    offset = x - core
    norm = np.linalg.norm(offset, axis=1)
    direction = np.zeros_like(offset)
    direction[:, 0] = 1.0
    far = norm > 0
    direction[far] = offset[far] / norm[far, None]
    d = norm - r
    return d, x - d[:, None] * direction


def _circle(centre: np.ndarray, radius: float) -> np.ndarray:
    angles = np.linspace(0.0, 2 * np.pi, _CIRCLE, endpoint=False)
    return centre + radius * np.column_stack([np.cos(angles), np.sin(angles)])


def convex_hull(points: np.ndarray) -> np.ndarray:
    """(m, 2) the convex hull of 2-D points, counter-clockwise, without collinear points."""
    unique = sorted({(round(float(a), 12), round(float(b), 12)) for a, b in points})
    if len(unique) < 3:
        return np.array(unique, dtype=float)

    def cross(o: tuple, a: tuple, b: tuple) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in unique:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 1e-15:
            lower.pop()
        lower.append(p)
    for p in reversed(unique):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 1e-15:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def outline_2d(
    solid: Solid, axes: tuple[int, int] = (0, 1), plane_size: float = PLANE_SIZE
) -> np.ndarray | None:
    """The outline in the panel of world axes `axes` (x-y: (0, 1), x-z: (0, 2)): (m, 2) a closed
    polygon (the last point not repeated) for the projection of a sphere, box or capsule; (2, 2)
    the two ends of a plane's trace (plane_size long, centred on its point) at the height of its
    point along the third axis; None for a plane parallel to the panel (it has no trace)."""
    i, j = axes
    if solid.kind == "plane":
        n = np.asarray(solid.normal, dtype=float)
        in_panel = np.array([n[i], n[j]])
        length = np.linalg.norm(in_panel)
        if length < 1e-9:
            return None
        direction = np.array([-in_panel[1], in_panel[0]]) / length
        point = solid.plane_point()[[i, j]]
        return np.stack(
            [point - 0.5 * plane_size * direction, point + 0.5 * plane_size * direction]
        )
    if solid.kind == "sphere" and solid.semi_axes is not None:
        a = np.asarray(solid.semi_axes, dtype=float)
        c = np.asarray(solid.centre, dtype=float)[[i, j]]
        angles = np.linspace(0.0, 2 * np.pi, _CIRCLE, endpoint=False)
        return c + np.column_stack([a[i] * np.cos(angles), a[j] * np.sin(angles)])
    core = solid.core_points()[:, [i, j]]
    if solid.radius > 0.0:
        core = np.vstack([_circle(p, solid.radius) for p in core])
    return convex_hull(core)


def _ring(
    centre: np.ndarray, u: np.ndarray, v: np.ndarray, radius: float, turn: float = 1.0
) -> np.ndarray:
    """(m, 3) a circle (or `turn` of one) of `radius` about `centre` in the plane of u, v."""
    angles = np.linspace(0.0, turn * 2 * np.pi, int(_CIRCLE * turn) + 1)
    return centre + radius * (np.outer(np.cos(angles), u) + np.outer(np.sin(angles), v))


def wireframe_3d(solid: Solid, plane_size: float = PLANE_SIZE) -> list[np.ndarray]:
    """Polylines ((m, 3) each) that draw the solid in 3-D (module comment; a plane's square
    plane_size wide)."""
    c = np.asarray(solid.centre, dtype=float)
    if solid.kind == "box":
        half = np.asarray(solid.half_extents, dtype=float) + solid.radius
        R = np.asarray(solid.rotation, dtype=float)
        lines = []
        for axis in range(3):
            others = [k for k in range(3) if k != axis]
            for a in (-1, 1):
                for b in (-1, 1):
                    ends = np.zeros((2, 3))
                    ends[:, axis] = [-half[axis], half[axis]]
                    ends[:, others[0]] = a * half[others[0]]
                    ends[:, others[1]] = b * half[others[1]]
                    lines.append(c + ends @ R.T)
        return lines
    if solid.kind == "plane":
        R = plane_rotation(solid.normal)
        u, v, n = R[:, 0], R[:, 1], R[:, 2]
        p = solid.plane_point()
        h = 0.5 * plane_size
        square = np.array(
            [p + h * (a * u + b * v) for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
        )
        lines = [np.vstack([square, square[:1]])]
        lines += [np.stack([p - h * w, p + h * w]) for w in (u, v)]  # the square's middle lines
        lines.append(np.stack([p, p + 0.1 * n]))  # the outward normal, 0.1 m
        return lines
    if solid.kind == "capsule":
        R = np.asarray(solid.rotation, dtype=float)
        u, v, a = R[:, 0], R[:, 1], R[:, 2]
        r, half = solid.radius, solid.half_length
        ends = (c - half * a, c + half * a)
        lines = [_ring(e, u, v, r) for e in ends]
        for w in (u, v, -u, -v):
            lines.append(np.stack([ends[0] + r * w, ends[1] + r * w]))
        for sign, end in zip((-1.0, 1.0), ends, strict=True):
            for w in (u, v):  # half circles over each end, in two planes through the axis
                lines.append(_ring(end, w, sign * a, r, turn=0.5))
        return lines
    semi = (
        np.asarray(solid.semi_axes, dtype=float)
        if solid.semi_axes is not None
        else np.full(3, solid.radius)
    )
    lines = []
    for longitude in np.linspace(0.0, np.pi, 6, endpoint=False):
        direction = np.array([np.cos(longitude), np.sin(longitude), 0.0])
        lines.append(c + semi * _ring(np.zeros(3), direction, np.array([0, 0, 1.0]), 1.0))
    for latitude in np.linspace(-np.pi / 3, np.pi / 3, 5):
        ring = _ring(
            np.array([0, 0, np.sin(latitude)]), np.eye(3)[0], np.eye(3)[1], np.cos(latitude)
        )
        lines.append(c + semi * ring)
    return lines
