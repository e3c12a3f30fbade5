"""The directions the opener is looked at from, for the renders and the drawing (numpy only)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ViewDirection:
    """An orthographic view: ``towards_eye`` points from the model to the viewer, ``right`` along the
    picture's X; the picture's Y (up) is towards_eye x right. Both unit vectors, square to each other."""

    name: str
    title: str
    towards_eye: tuple[float, float, float]
    right: tuple[float, float, float]

    @property
    def up(self) -> np.ndarray:
        return np.cross(np.asarray(self.towards_eye, dtype=float), np.asarray(self.right, dtype=float))

    def to_2d(self, points) -> np.ndarray:
        """(X, Y) mm of frame points (n, 3) in this view."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        return np.column_stack([p @ np.asarray(self.right, dtype=float), p @ self.up])


def looking(name: str, title: str, towards_eye, up) -> ViewDirection:
    """The view from ``towards_eye`` with ``up`` (made square to it) as the picture's up."""
    eye = np.asarray(towards_eye, dtype=float)
    eye = eye / np.linalg.norm(eye)
    u = np.asarray(up, dtype=float)
    u = u - (u @ eye) * eye
    u = u / np.linalg.norm(u)
    right = np.cross(u, eye)
    return ViewDirection(name, title, tuple(float(c) for c in eye), tuple(float(c) for c in right))


#: The drawing's principal views (first-angle projection) and the renders' front and side views.
FRONT = ViewDirection("front", "FRONT: looking against the travel (along -x)", (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
SIDE = ViewDirection("side", "SIDE: from the opener's right (along +y)", (0.0, -1.0, 0.0), (1.0, 0.0, 0.0))
TOP = ViewDirection("top", "TOP: looking down (along -z)", (0.0, 0.0, 1.0), (0.0, 1.0, 0.0))
#: The renders' isometric view and their top view (travel up, unlike the drawing's).
ISO = looking("iso", "isometric, from the front left and above", (1.0, 1.0, 1.0), (0.0, 0.0, 1.0))
TOP_TRAVEL_UP = looking("top", "top: looking down (along -z), travel up", (0.0, 0.0, 1.0), (1.0, 0.0, 0.0))
