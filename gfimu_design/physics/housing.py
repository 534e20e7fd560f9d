"""A housing the accelerometers must fit in, centred on O: a cube of edge a, a box of edges
a × b × c along x, y, z, or a sphere of radius R. A layout placed in it takes the largest
lever arm at which every accelerometer's sensing point is inside (the package around each
point is the user's margin to take off).

At unit lever arm a layout's points ``p_i`` give ``v = min_k (a_k/2) / max_i |p_ik|`` in a
box of edges a_k (a cube: all a) and ``v = R / max_i ‖p_i‖ = R`` in a sphere. In a 60 mm
cube: the six-unit, the cube and the nine 30 mm, the tetrahedron 30·√3 = 51.96 mm (its
vertices are the cube's corners). The housing a design fits (:meth:`Housing.fitted`) is the
smallest of the same shape and proportions that holds its layout at its lever arm: the
size a buyer counts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .array import AccelerometerArray
from .checks import positive

SHAPES = ("cube", "box", "sphere")


@dataclass(frozen=True)
class Housing:
    """A cube (``size_m`` its edge), a sphere (``size_m`` its radius) or a box (``edges_m``
    its edges along x, y, z; ``size_m`` the longest), centred on O: :meth:`box` makes one."""

    shape: str
    size_m: float
    edges_m: tuple[float, ...] = ()

    def __post_init__(self):
        if self.shape not in SHAPES:
            raise InputError("housing", f"a shape among {', '.join(SHAPES)}", self.shape)
        positive(self.size_m, "housing")
        if (self.shape == "box") != (len(self.edges_m) == 3) or (
                self.edges_m and max(self.edges_m) != self.size_m):
            raise InputError("housing", "three edges for a box (the longest its size), none "
                                        "otherwise", self.edges_m)
        for edge in self.edges_m:
            positive(edge, "housing")

    @classmethod
    def box(cls, edges_m) -> Housing:
        """A box of edges (a, b, c) along x, y, z (m)."""
        edges = tuple(float(edge) for edge in edges_m)
        return cls("box", max(edges), edges)

    @property
    def half_extents(self) -> np.ndarray:
        """Half the extent along x, y, z (m): half the edges, or the sphere's radius."""
        if self.shape == "box":
            return 0.5 * np.array(self.edges_m)
        return np.full(3, self.size_m if self.shape == "sphere" else 0.5 * self.size_m)

    def lever_arm(self, array: AccelerometerArray) -> float:
        """The largest lever arm v (m) at which ``array``'s layout fits in the housing."""
        points = array.layout().positions
        if self.shape == "sphere":
            return self.size_m / float(np.max(np.linalg.norm(points, axis=1)))
        reach = np.max(np.abs(points), axis=0)
        with np.errstate(divide="ignore"):
            return float(np.min(self.half_extents / reach))

    @property
    def volume_m3(self) -> float:
        """The housing's volume (m³): a³, a·b·c, or 4/3·π·R³."""
        if self.shape == "sphere":
            return 4.0 / 3.0 * np.pi * self.size_m ** 3
        return float(np.prod(2.0 * self.half_extents))

    def fitted(self, array: AccelerometerArray, lever_arm: float) -> Housing:
        """The smallest housing of this shape and proportions that holds ``array``'s layout
        at ``lever_arm`` (this one scaled by ``lever_arm`` over :meth:`lever_arm`)."""
        scale = lever_arm / self.lever_arm(array)
        if self.shape == "box":
            return Housing.box([edge * scale for edge in self.edges_m])
        return Housing(self.shape, self.size_m * scale)

    def __str__(self) -> str:
        """E.g. ``cube of edge 60 mm``, ``box of 60 × 40 × 30 mm``."""
        if self.shape == "box":
            return "box of " + " × ".join(f"{edge * 1e3:.4g}" for edge in self.edges_m) + " mm"
        size = f"{self.size_m * 1e3:.4g} mm"
        return f"cube of edge {size}" if self.shape == "cube" else f"sphere of radius {size}"
