"""Top-down pictures of the mapless-navigation worlds (``render_mode="rgb_array"``).

The drawing is plain NumPy on a uint8 image: polygons filled by the even-odd rule, discs and
rings by distance to their centre, rays as dense point samples. The walls and obstacles are
drawn once per world into a background that each frame copies.
"""

from __future__ import annotations

import math

import numpy as np

from ._nav_world import World


class Renderer:
    """Top-down rgb image of a world: walls, obstacles, goal, robot, heading and lidar rays.

    Args:
        world: the world to draw (its walls and obstacles make the cached background).
        size: side of the square image (pixels).
        robot_radius: radius of the robot's disc (m).
        beam_angles_deg: the lidar beams' angles from the heading (degrees, left positive).
    """

    FLOOR = (236, 236, 232)
    WALL = (60, 60, 66)
    OBSTACLE = (150, 112, 76)
    GOAL = (40, 170, 60)
    ROBOT = (40, 90, 200)
    RAY = (250, 150, 30)
    HIT = (220, 30, 30)

    def __init__(self, world: World, size: int, robot_radius: float, beam_angles_deg: np.ndarray):
        xmin, ymin, xmax, ymax = world.bounds
        self.size = size
        self.robot_radius = robot_radius
        self.beam_angles = np.radians(beam_angles_deg)
        self.scale = (size - 8) / max(xmax - xmin, ymax - ymin)
        self.origin = np.array(
            [
                xmin - (size / self.scale - (xmax - xmin)) / 2,
                ymax + (size / self.scale - (ymax - ymin)) / 2,
            ]
        )
        image = np.empty((size, size, 3), dtype=np.uint8)
        image[:] = self.FLOOR
        for polygons, colour in ((world.walls, self.WALL), (world.obstacles, self.OBSTACLE)):
            for poly in polygons:
                self._fill_polygon(image, poly, colour)
        self.background = image

    def to_pixels(self, points: np.ndarray) -> np.ndarray:
        """World ``(..., 2)`` points to (column, row) pixel coordinates."""
        return np.stack(
            [
                (points[..., 0] - self.origin[0]) * self.scale,
                (self.origin[1] - points[..., 1]) * self.scale,
            ],
            axis=-1,
        )

    def _fill_polygon(self, image: np.ndarray, poly: np.ndarray, colour) -> None:
        px = self.to_pixels(poly)
        c0, r0 = np.floor(px.min(axis=0)).astype(int).clip(0, self.size)
        c1, r1 = np.ceil(px.max(axis=0)).astype(int).clip(0, self.size)
        cols, rows = np.meshgrid(np.arange(c0, c1) + 0.5, np.arange(r0, r1) + 0.5)
        inside = np.zeros(cols.shape, dtype=bool)
        for (xa, ya), (xb, yb) in zip(px, np.roll(px, -1, axis=0), strict=True):
            if ya == yb:
                continue
            crosses = (ya > rows) != (yb > rows)
            x_at = xa + (rows - ya) * (xb - xa) / (yb - ya)
            inside ^= crosses & (cols < x_at)
        image[r0:r1, c0:c1][inside] = colour

    def _disc(self, image, centre, radius_m, colour, ring: bool = False) -> None:
        c, r = self.to_pixels(np.asarray(centre))
        radius = max(radius_m * self.scale, 1.5)
        c0, r0 = max(int(c - radius - 1), 0), max(int(r - radius - 1), 0)
        c1, r1 = min(int(c + radius + 2), self.size), min(int(r + radius + 2), self.size)
        cols, rows = np.meshgrid(np.arange(c0, c1) + 0.5, np.arange(r0, r1) + 0.5)
        dist = np.hypot(cols - c, rows - r)
        mask = np.abs(dist - radius) < 1.0 if ring else dist <= radius
        image[r0:r1, c0:c1][mask] = colour

    def _lines(self, image, start: np.ndarray, ends: np.ndarray, colour) -> None:
        p0 = self.to_pixels(start)
        p1 = self.to_pixels(ends)
        n = int(np.ceil(np.max(np.hypot(*(p1 - p0).T)))) * 2 + 2
        t = np.linspace(0.0, 1.0, n)[None, :, None]
        points = np.floor(p0 + t * (p1 - p0)[:, None, :]).astype(int).reshape(-1, 2)
        keep = np.all((points >= 0) & (points < self.size), axis=1)
        image[points[keep, 1], points[keep, 0]] = colour

    def frame(self, pose, goal, scan, goal_radius) -> np.ndarray:
        """The image for one robot state."""
        image = self.background.copy()
        x, y, yaw = pose
        angles = yaw + self.beam_angles
        hits = np.column_stack([x + scan * np.cos(angles), y + scan * np.sin(angles)])
        self._disc(image, goal, goal_radius, self.GOAL, ring=True)
        self._disc(image, goal, 0.12, self.GOAL)
        self._lines(image, np.array([x, y]), hits, self.RAY)
        for hit in hits:
            self._disc(image, hit, 0.04, self.HIT)
        radius = self.robot_radius
        self._disc(image, (x, y), radius, self.ROBOT)
        tip = np.array([[x + radius * math.cos(yaw), y + radius * math.sin(yaw)]])
        self._lines(image, np.array([x, y]), tip, (255, 255, 255))
        return image
