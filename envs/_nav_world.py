"""World files of the mapless-navigation envs: format, loading, validation, sampling.

A world is a JSON (``.json``) or YAML (``.yaml``/``.yml``) file, or a mapping with the same
content. Coordinates are metres in a right-handed x-y frame; angles are radians.

``name`` (string, required)
    Shown in messages and renders.
``description``, ``reference`` (strings, optional)
    Free text: what the world is and where its layout comes from.
``collision_distance`` (number > 0, required)
    The episode ends in a collision when the robot centre comes closer than this to any wall
    or obstacle (0.35 m in the training stages, 0.18 m, the robot footprint, in the test world).
    The env kwarg ``collision_distance`` overrides it.
``walls``, ``obstacles`` (lists of polygons; ``walls`` required, at least one)
    A polygon is a list of at least three ``[x, y]`` vertices, in either orientation, not
    self-intersecting; consecutive vertices are joined and the last joins the first. Polygons
    are solid (the robot lives outside all of them) and may overlap. Walls and obstacles are
    treated alike by the simulator; they are drawn in different colours.
``start_regions``, ``goal_regions`` (lists of ``[xmin, ymin, xmax, ymax]`` rectangles)
    Continuous sampling: a rectangle is picked with probability proportional to its area
    (uniformly if all are degenerate; ``[x, y, x, y]`` is a fixed point), then a point
    uniformly inside it. A point is rejected and redrawn when it lies inside a polygon or closer
    than ``clearance`` to one, and a start-goal pair when the two are less than
    ``min_start_goal_distance`` apart. The start yaw is uniform in ``[0, 2*pi)``.
``start_grid``, ``goal_grid`` (grid mappings; ``start_grid`` may also be ``"goal_grid"``)
    Grid sampling, the rules of Tang et al.'s training code: starts and goals are points of
    finite sets. A grid mapping has ``region`` (``[xmin, ymin, xmax, ymax]``) and ``step``
    (number > 0): its points are ``(xmin + i * step, ymin + j * step)`` for ``i = 0, 1, ...``
    up to ``ceil((xmax - xmin) / step) - 1`` and likewise ``j`` (the upper ends excluded, as
    ``numpy.mgrid[xmin:xmax:step]`` computes them; a degenerate side, ``xmin == xmax``, gives
    the one coordinate ``xmin``, so ``[x, y, x, y]`` is a fixed point).
    Optional: ``margin`` (number >= 0, default 0), ``ring`` (a polygon: points closer than
    ``margin`` to its outline are dropped, points inside it are kept; the room's wall in the
    authors' rules) and ``exclude`` (polygons: points inside one or closer than ``margin`` to
    it are dropped); points inside a wall or obstacle or closer than ``clearance`` to one are
    dropped too. ``"start_grid": "goal_grid"`` draws starts from the goal grid's points. Per
    episode the goal is drawn uniformly from the goal points that have a start point at least
    ``min_start_goal_distance`` away, then the start uniformly from those start points (the
    distribution of the authors' draw-then-redraw loop); the start yaw is uniform in
    ``[0, 2*pi)``. A world samples either by regions (both lists) or by grids (both grids).
``clearance`` (number >= 0, optional, default ``collision_distance``)
    Minimum distance of sampled starts and goals from every polygon.
``min_start_goal_distance`` (number >= 0, optional, default 0)
    Minimum straight-line distance between a sampled start and its goal.
``pairs`` (list of ``{"start": [x, y, yaw], "goal": [x, y]}``, optional)
    Fixed episodes. A world with pairs plays them (``reset(options={"pair": i})`` or in turn)
    and needs no sampling rules; a world without pairs needs both region lists or both grids.
``generator`` (mapping, optional)
    Provenance of a generated world (script and seed); not interpreted.

Invalid files raise ``ValueError("world file <path>: <problem>")``.
"""

from __future__ import annotations

import functools
import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import jsonschema
import numpy as np
import yaml

from . import _nav_kernels as kernels

WORLD_DIR = Path(__file__).resolve().parent / "worlds"
BUILTIN_WORLDS = (
    "stage1",
    "stage2",
    "stage3",
    "stage4",
    "test",
    "generated-test",
    "drawn-stage1",
    "drawn-stage2",
    "drawn-stage3",
    "drawn-stage4",
)
"""Names of the worlds shipped in ``worlds/`` (``<name>.json``)."""
MAX_SAMPLING_TRIES = 10_000
MAX_GRID_POINTS = 1_000_000
_CANDIDATES = 16

_POINT = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}
_POLYGON = {"type": "array", "items": _POINT, "minItems": 3}
_RECT = {"type": "array", "items": {"type": "number"}, "minItems": 4, "maxItems": 4}
_POSE = {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3}
_GRID = {
    "type": "object",
    "required": ["region", "step"],
    "additionalProperties": False,
    "properties": {
        "region": _RECT,
        "step": {"type": "number", "exclusiveMinimum": 0},
        "margin": {"type": "number", "minimum": 0},
        "ring": _POLYGON,
        "exclude": {"type": "array", "items": _POLYGON},
    },
}
SCHEMA = {
    "type": "object",
    "required": ["name", "collision_distance", "walls"],
    "additionalProperties": False,
    "properties": {
        "name": {"type": "string", "minLength": 1},
        "description": {"type": "string"},
        "reference": {"type": "string"},
        "collision_distance": {"type": "number", "exclusiveMinimum": 0},
        "clearance": {"type": "number", "minimum": 0},
        "min_start_goal_distance": {"type": "number", "minimum": 0},
        "walls": {"type": "array", "items": _POLYGON, "minItems": 1},
        "obstacles": {"type": "array", "items": _POLYGON},
        "start_regions": {"type": "array", "items": _RECT, "minItems": 1},
        "goal_regions": {"type": "array", "items": _RECT, "minItems": 1},
        "start_grid": {"oneOf": [_GRID, {"const": "goal_grid"}]},
        "goal_grid": _GRID,
        "pairs": {
            "type": "array",
            "minItems": 1,
            "items": {
                "type": "object",
                "required": ["start", "goal"],
                "additionalProperties": False,
                "properties": {"start": _POSE, "goal": _POINT},
            },
        },
        "generator": {"type": "object"},
    },
}
"""JSON Schema of a world file (structure only; :func:`world_from_mapping` checks the rest)."""


@dataclass(frozen=True, eq=False)
class World:
    """A validated world: polygons (counter-clockwise), sampling rules and packed segments.

    ``start_points`` and ``goal_points`` are the ``(n, 2)`` point sets of a grid-sampled world
    (empty otherwise), after every exclusion rule of the module docstring; ``drawable_goals``
    the goal points with a start point ``min_start_goal_distance`` away, which goals are drawn
    from.
    """

    name: str
    source: str
    walls: tuple[np.ndarray, ...]
    obstacles: tuple[np.ndarray, ...]
    start_regions: np.ndarray
    goal_regions: np.ndarray
    collision_distance: float
    clearance: float
    min_start_goal_distance: float
    pairs: np.ndarray
    segments: np.ndarray
    start_points: np.ndarray
    goal_points: np.ndarray
    drawable_goals: np.ndarray

    @property
    def polygons(self) -> tuple[np.ndarray, ...]:
        """Walls then obstacles, each a ``(k, 2)`` counter-clockwise vertex array."""
        return self.walls + self.obstacles

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of every polygon vertex."""
        points = np.concatenate(self.polygons)
        return (*points.min(axis=0).tolist(), *points.max(axis=0).tolist())

    def free_clearance(self, x: float, y: float) -> float:
        """Distance from ``(x, y)`` to the nearest polygon, or -1 inside a polygon."""
        return kernels.free_clearance(float(x), float(y), self.segments, 0, len(self.segments))

    def sample_episode(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """A start pose ``(x, y, yaw)`` and goal ``(x, y)`` drawn by the world's rules."""
        if len(self.drawable_goals):
            return self._sample_from_grids(rng)
        for _ in range(MAX_SAMPLING_TRIES):
            start = _sample_point(self.start_regions, rng)
            goal = _sample_point(self.goal_regions, rng)
            if (
                self.free_clearance(*start) >= self.clearance
                and self.free_clearance(*goal) >= self.clearance
                and math.dist(start, goal) >= self.min_start_goal_distance
            ):
                yaw = rng.uniform(0.0, 2.0 * math.pi)
                return np.array([*start, yaw]), np.array(goal)
        raise ValueError(
            f"world file {self.source}: no valid start-goal pair in {MAX_SAMPLING_TRIES} draws "
            f"(clearance {self.clearance} m, min_start_goal_distance "
            f"{self.min_start_goal_distance} m); enlarge the regions or relax the limits"
        )

    def _sample_from_grids(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Goal uniform over :attr:`drawable_goals`, then start uniform over the start points
        far enough from it: first by a batch of uniform candidates (the first far one), else
        from the full list (both are uniform over the far start points)."""
        goal = self.drawable_goals[rng.integers(len(self.drawable_goals))]
        candidates = self.start_points[rng.integers(len(self.start_points), size=_CANDIDATES)]
        far = candidates[_distances(candidates, goal) >= self.min_start_goal_distance]
        if len(far):
            start = far[0]
        else:
            far = self.start_points[
                _distances(self.start_points, goal) >= self.min_start_goal_distance
            ]
            start = far[rng.integers(len(far))]
        yaw = rng.uniform(0.0, 2.0 * math.pi)
        return np.array([*start, yaw]), goal.copy()


def _distances(points: np.ndarray, to: np.ndarray) -> np.ndarray:
    """Euclidean distance of each of ``points`` ``(n, 2)`` to the point ``to``."""
    return np.hypot(points[:, 0] - to[0], points[:, 1] - to[1])


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """Vertices of the convex hull of ``points`` (monotone chain; any degenerate set works)."""
    ordered = np.unique(points, axis=0).tolist()
    if len(ordered) <= 2:
        return np.array(ordered)

    def chain(sequence) -> list:
        hull: list = []
        for q in sequence:
            while (
                len(hull) >= 2
                and (
                    (hull[-1][0] - hull[-2][0]) * (q[1] - hull[-2][1])
                    - (hull[-1][1] - hull[-2][1]) * (q[0] - hull[-2][0])
                )
                <= 0
            ):
                hull.pop()
            hull.append(q)
        return hull[:-1]

    return np.array(chain(ordered) + chain(ordered[::-1]))


def _drawable_goals(goals: np.ndarray, starts: np.ndarray, distance: float) -> np.ndarray:
    """The goals with a start at least ``distance`` away: the farthest start from any point is
    a vertex of the starts' convex hull."""
    hull = _convex_hull(starts)
    farthest = np.max(np.hypot(goals[:, :1] - hull[:, 0], goals[:, 1:] - hull[:, 1]), axis=1)
    return goals[farthest >= distance]


def _sample_point(regions: np.ndarray, rng: np.random.Generator) -> tuple[float, float]:
    if len(regions) > 1:
        areas = (regions[:, 2] - regions[:, 0]) * (regions[:, 3] - regions[:, 1])
        weights = areas if areas.sum() > 0 else np.ones(len(regions))
        index = int(np.searchsorted(np.cumsum(weights), rng.random() * weights.sum(), "right"))
        region = regions[min(index, len(regions) - 1)]
    else:
        region = regions[0]
    return rng.uniform(region[0], region[2]), rng.uniform(region[1], region[3])


def polygon_segments(polygons) -> np.ndarray:
    """Rows ``(ax, ay, ex, ey, 1/|e|^2)`` for every edge of the (counter-clockwise) polygons."""
    rows = []
    for poly in polygons:
        edges = np.roll(poly, -1, axis=0) - poly
        inv = 1.0 / np.einsum("ij,ij->i", edges, edges)
        rows.append(np.column_stack([poly, edges, inv]))
    return np.ascontiguousarray(np.concatenate(rows), dtype=np.float64)


def _signed_area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _segments_touch(p1, p2, q1, q2) -> bool:
    """Whether closed segments p1-p2 and q1-q2 share a point."""

    def orient(a, b, c) -> float:
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    def on_segment(a, b, c) -> bool:
        return min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(
            a[1], b[1]
        )

    d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
    d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
    if ((d1 > 0 > d2) or (d1 < 0 < d2)) and ((d3 > 0 > d4) or (d3 < 0 < d4)):
        return True
    return any(
        d == 0 and on_segment(a, b, c)
        for d, a, b, c in ((d1, q1, q2, p1), (d2, q1, q2, p2), (d3, p1, p2, q1), (d4, p1, p2, q2))
    )


def _polygon(vertices, where: str) -> np.ndarray:
    poly = np.asarray(vertices, dtype=np.float64)
    if not np.all(np.isfinite(poly)):
        raise ValueError(f"{where} has a non-finite coordinate")
    n = len(poly)
    edges = np.roll(poly, -1, axis=0) - poly
    if np.any(np.all(edges == 0.0, axis=1)):
        raise ValueError(f"{where} repeats a vertex (zero-length edge)")
    area = _signed_area(poly)
    if abs(area) < 1e-9:
        raise ValueError(f"{where} has zero area")
    for i in range(n):
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue
            if _segments_touch(poly[i], poly[(i + 1) % n], poly[j], poly[(j + 1) % n]):
                raise ValueError(f"{where} intersects itself (edges {i} and {j})")
    return poly if area > 0 else poly[::-1].copy()


def _outline_distance(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance from each of ``points`` ``(n, 2)`` to the nearest edge of ``poly``."""
    a = poly[None, :, :]
    e = (np.roll(poly, -1, axis=0) - poly)[None, :, :]
    rel = points[:, None, :] - a
    t = np.clip(np.sum(rel * e, axis=-1) / np.sum(e * e, axis=-1), 0.0, 1.0)
    return np.min(np.hypot(*np.moveaxis(rel - t[..., None] * e, -1, 0)), axis=1)


def _inside(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Whether each of ``points`` lies inside ``poly`` (crossing count)."""
    x, y = points[:, :1], points[:, 1:]
    ax, ay = poly[:, 0], poly[:, 1]
    bx, by = np.roll(ax, -1), np.roll(ay, -1)
    straddles = (ay > y) != (by > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        crossing = ax + (y - ay) * (bx - ax) / (by - ay)
    return np.count_nonzero(straddles & (x < crossing), axis=1) % 2 == 1


def _grid_axis(lo: float, hi: float, step: float) -> np.ndarray:
    """``lo + i * step`` for ``i < ceil((hi - lo) / step)`` (``numpy.mgrid[lo:hi:step]``)."""
    return np.array([lo]) if lo == hi else np.arange(math.ceil((hi - lo) / step)) * step + lo


def _grid_points(grid: Mapping, where: str, solids: tuple, clearance: float) -> np.ndarray:
    """The points of a grid mapping (module docstring) that pass its rules."""
    (x0, y0, x1, y1) = _regions([grid["region"]], f"{where}/region")[0]
    step = float(grid["step"])
    xs, ys = _grid_axis(x0, x1, step), _grid_axis(y0, y1, step)
    if len(xs) * len(ys) > MAX_GRID_POINTS:
        raise ValueError(
            f"{where} has {len(xs) * len(ys)} points, more than {MAX_GRID_POINTS}; "
            "use a larger step or a smaller region"
        )
    points = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)
    margin = float(grid.get("margin", 0.0))
    keep = np.ones(len(points), dtype=bool)
    if "ring" in grid:
        keep &= _outline_distance(points, _polygon(grid["ring"], f"{where}/ring")) >= margin
    excluded = [_polygon(p, f"{where}/exclude[{k}]") for k, p in enumerate(grid.get("exclude", []))]
    for poly, limit in [(p, margin) for p in excluded] + [(p, clearance) for p in solids]:
        keep &= ~_inside(points, poly) & (_outline_distance(points, poly) >= limit)
    if not keep.any():
        raise ValueError(f"{where} keeps no point (all excluded by its rules or the polygons)")
    return points[keep]


def _regions(rects, where: str) -> np.ndarray:
    array = np.asarray(rects, dtype=np.float64).reshape(-1, 4)
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{where} has a non-finite coordinate")
    for k, (x0, y0, x1, y1) in enumerate(array):
        if x0 > x1 or y0 > y1:
            raise ValueError(f"{where}[{k}] must be [xmin, ymin, xmax, ymax], got {rects[k]}")
    return array


def world_from_mapping(data, source: str) -> World:
    """Validate a parsed world (see the module docstring) and build it.

    Raises:
        ValueError: ``"world file <source>: <problem>"`` for anything invalid.
    """
    try:
        return _build(data, source)
    except jsonschema.ValidationError as exc:
        where = "/".join(str(p) for p in exc.absolute_path) or "top level"
        raise ValueError(f"world file {source}: at {where}: {exc.message}") from None
    except ValueError as exc:
        if str(exc).startswith("world file "):
            raise
        raise ValueError(f"world file {source}: {exc}") from None


def _build(data, source: str) -> World:
    jsonschema.validate(data, SCHEMA)
    walls = tuple(_polygon(p, f"walls[{k}]") for k, p in enumerate(data["walls"]))
    obstacles = tuple(
        _polygon(p, f"obstacles[{k}]") for k, p in enumerate(data.get("obstacles", []))
    )
    collision_distance = float(data["collision_distance"])
    pairs = np.array(
        [[*p["start"], *p["goal"]] for p in data.get("pairs", [])], dtype=np.float64
    ).reshape(-1, 5)
    region_keys = [key for key in ("start_regions", "goal_regions") if key in data]
    grid_keys = [key for key in ("start_grid", "goal_grid") if key in data]
    if region_keys and grid_keys:
        raise ValueError(
            f"samples either by regions or by grids, not both ({region_keys + grid_keys})"
        )
    if not len(pairs) and len(region_keys) < 2 and len(grid_keys) < 2:
        raise ValueError(
            "needs either 'pairs', both 'start_regions' and 'goal_regions', "
            "or both 'start_grid' and 'goal_grid'"
        )
    if not np.all(np.isfinite(pairs)):
        raise ValueError("pairs hold a non-finite number")
    clearance = float(data.get("clearance", collision_distance))
    goal_points = start_points = drawable = np.zeros((0, 2))
    if len(grid_keys) == 2:
        solids = walls + obstacles
        goal_points = _grid_points(data["goal_grid"], "goal_grid", solids, clearance)
        start_grid = data["start_grid"]
        start_points = (
            goal_points
            if start_grid == "goal_grid"
            else _grid_points(start_grid, "start_grid", solids, clearance)
        )
        distance = float(data.get("min_start_goal_distance", 0.0))
        drawable = _drawable_goals(goal_points, start_points, distance)
        if not len(drawable):
            raise ValueError(f"no goal point has a start point {distance} m away")
    world = World(
        name=data["name"],
        source=source,
        walls=walls,
        obstacles=obstacles,
        start_regions=_regions(data.get("start_regions", []), "start_regions"),
        goal_regions=_regions(data.get("goal_regions", []), "goal_regions"),
        collision_distance=collision_distance,
        clearance=clearance,
        min_start_goal_distance=float(data.get("min_start_goal_distance", 0.0)),
        pairs=pairs,
        segments=polygon_segments(walls + obstacles),
        start_points=start_points,
        goal_points=goal_points,
        drawable_goals=drawable,
    )
    for k, (sx, sy, _, gx, gy) in enumerate(pairs):
        if world.free_clearance(sx, sy) < collision_distance:
            raise ValueError(f"pairs[{k}] starts inside or within collision distance of a wall")
        if world.free_clearance(gx, gy) < 0.0:
            raise ValueError(f"pairs[{k}] has its goal inside a polygon")
    if not len(pairs):
        world.sample_episode(np.random.default_rng(0))
    return world


def dump_world(data: Mapping) -> str:
    """A world mapping as JSON text with one polygon, region or pair per line."""
    lines = []
    for key, value in data.items():
        if isinstance(value, list) and value and isinstance(value[0], list | dict):
            items = ",\n".join(f"    {json.dumps(item)}" for item in value)
            lines.append(f"  {json.dumps(key)}: [\n{items}\n  ]")
        else:
            lines.append(f"  {json.dumps(key)}: {json.dumps(value)}")
    return "{\n" + ",\n".join(lines) + "\n}\n"


def _read(path: Path):
    try:
        text = path.read_text()
    except OSError as exc:
        raise ValueError(f"world file {path}: cannot be read ({exc.strerror})") from None
    try:
        if path.suffix in (".yaml", ".yml"):
            return yaml.safe_load(text)
        return json.loads(text)
    except (json.JSONDecodeError, yaml.YAMLError) as exc:
        kind = "YAML" if path.suffix in (".yaml", ".yml") else "JSON"
        raise ValueError(f"world file {path}: not valid {kind} ({exc})") from None


@functools.lru_cache(maxsize=64)
def _load_file(path: Path, mtime_ns: int) -> World:
    del mtime_ns  # part of the cache key only: an edited file is read again
    return world_from_mapping(_read(path), str(path))


def load_world(world: str | os.PathLike | Mapping) -> World:
    """A built-in world by name (:data:`BUILTIN_WORLDS`), a file, or a mapping."""
    if isinstance(world, Mapping):
        try:
            data = json.loads(json.dumps(world))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"world file <mapping>: not JSON-like data ({exc})") from None
        return world_from_mapping(data, "<mapping>")
    if not isinstance(world, str | os.PathLike):
        raise ValueError(
            f"world must be one of {BUILTIN_WORLDS}, a path or a mapping, got {world!r}"
        )
    path = WORLD_DIR / f"{world}.json" if world in BUILTIN_WORLDS else Path(world).resolve()
    if not path.is_file():
        raise ValueError(
            f"world file {path}: no such file (built-in worlds: {', '.join(BUILTIN_WORLDS)})"
        )
    return _load_file(path, path.stat().st_mtime_ns)
