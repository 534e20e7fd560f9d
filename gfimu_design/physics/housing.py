"""A housing the accelerometers must fit in, centred on O: a cube of edge a or a sphere of
radius R. A layout placed in it takes the largest lever arm at which every accelerometer's
sensing point is inside (the package around each point is the user's margin to take off).

At unit lever arm a layout's points ``p_i`` give ``v = (a/2) / max_i ‖p_i‖_∞`` in a cube and
``v = R / max_i ‖p_i‖ = R`` in a sphere. In a 60 mm cube: the six-unit, the cube and the nine
30 mm, the tetrahedron 30·√3 = 51.96 mm (its vertices are the cube's corners).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .array import AccelerometerArray
from .checks import positive

SHAPES = ("cube", "sphere")


@dataclass(frozen=True)
class Housing:
    """A cube (``size_m`` its edge) or a sphere (``size_m`` its radius) centred on O."""

    shape: str
    size_m: float

    def __post_init__(self):
        if self.shape not in SHAPES:
            raise InputError("housing", f"a shape among {', '.join(SHAPES)}", self.shape)
        positive(self.size_m, "housing")

    def lever_arm(self, array: AccelerometerArray) -> float:
        """The largest lever arm v (m) at which ``array``'s layout fits in the housing."""
        points = array.layout().positions
        if self.shape == "sphere":
            return self.size_m / float(np.max(np.linalg.norm(points, axis=1)))
        return 0.5 * self.size_m / float(np.max(np.abs(points)))

    def __str__(self) -> str:
        """E.g. ``cube of edge 60 mm``."""
        size = f"{self.size_m * 1e3:.6g} mm"
        return f"cube of edge {size}" if self.shape == "cube" else f"sphere of radius {size}"
