"""A production model: how the static errors of built units spread inside a sheet's box.

Each scalar error of each accelerometer is drawn independently: the bias, the scale factor,
the two components of its cross-axis vector (in the plane across the axis, then made
orthogonal to the real axis), the two angles of its misalignment (a tilt across the
nominal axis, of angle the length of the pair) and the three coordinates of its position
error. A unit with any error outside its tolerance box (a bias or scale factor beyond its
own, a tilt beyond ε, a cross-axis vector or position offset longer than its tolerance) is
screened out and built again, as a vendor screens out-of-spec parts: every unit drawn is
legal for the sheet.

``normal`` (the default)
    Each scalar normal with σ = tolerance/``sigmas`` (3: a datasheet's ±3σ limit), screened.
``uniform``
    Uniform in the box: bias and scale factor in ±tolerance, the tilt and the cross-axis
    vector uniform over their discs, the position error over its ball.

Screening a unit whole and screening each error on its own give the same law (the box is a
product of each error's own), so each error is drawn by rejection on its own. Draws are made
at unit tolerance (:func:`standard_units`) and scaled by a sheet (:func:`scaled`): the same
seed gives the same units, in proportion, for every sheet (common random numbers).
Noise is not drawn: it takes its worst sign at k·σ, as in the joint grade.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..physics.array import AccelerometerArray, axis_frame, tilted_axes
from ..physics.witness import orthogonal
from .choices import DEFAULT_FRACTION, DISTRIBUTIONS

DEFAULT_SIGMAS = 3.0
MAX_FRACTION = 0.9999
"""The largest yield asked: its certification draws about 125,000 units (40 s here)."""


@dataclass(frozen=True)
class ProductionModel:
    """The yield asked (``fraction`` of units that must meet Δω* at every state) and how the
    errors spread (``distribution``; a tolerance is ``sigmas``·σ of a normal one)."""

    fraction: float = DEFAULT_FRACTION
    distribution: str = "normal"
    sigmas: float = DEFAULT_SIGMAS

    def __post_init__(self):
        if not (isinstance(self.fraction, (int, float))
                and 0.0 < self.fraction <= MAX_FRACTION):
            raise InputError("yield_fraction", f"a fraction of units above 0 and at most "
                                               f"{MAX_FRACTION} (certifying more takes over "
                                               "10^5 units; 100 % is the joint grade's worst "
                                               "case), e.g. '99.73 %' or 0.9973",
                             self.fraction)
        if self.distribution not in DISTRIBUTIONS:
            raise InputError("yield_model", f"one of {', '.join(DISTRIBUTIONS)}",
                             self.distribution)

    def record(self) -> dict:
        """The model as the JSON records it (``yield_model``)."""
        spread = (f"normal, σ = tolerance/{self.sigmas:g}" if self.distribution == "normal"
                  else "uniform over its box")
        return {"distribution": self.distribution, "sigma_per_tolerance":
                1.0 / self.sigmas if self.distribution == "normal" else None,
                "independent": True, "screened": True, "noise": "k·σ, worst sign",
                "text": f"each error of each accelerometer independent, {spread}; a unit "
                        "with any error outside its box screened out; noise at k·σ of worst "
                        "sign"}


def _screened_normal(rng, count: int, width: int, sigmas: float) -> np.ndarray:
    """``count`` draws (count, width) of a standard normal vector of σ = 1/sigmas, screened
    to length ≤ 1."""
    found = np.empty((0, width))
    while len(found) < count:
        draw = rng.normal(scale=1.0 / sigmas, size=(2 * (count - len(found)) + 16, width))
        found = np.vstack([found, draw[np.linalg.norm(draw, axis=-1) <= 1.0]])
    return found[:count]


def _uniform_ball(rng, count: int, width: int) -> np.ndarray:
    """``count`` points uniform in the unit ball of dimension ``width``."""
    direction = rng.normal(size=(count, width))
    direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
    return direction * rng.uniform(size=(count, 1)) ** (1.0 / width)


WIDTHS = {"bias": 1, "scale": 1, "cross": 2, "tilt": 2, "dp": 3}
"""How many scalar errors each error of an accelerometer has."""


def standard_units(model: ProductionModel, units: int, accelerometers: int,
                   seed) -> dict[str, np.ndarray]:
    """``units`` units of ``accelerometers`` drawn at unit tolerance: per error of WIDTHS an
    array (units, accelerometers, width), each error's length at most 1."""
    rng = np.random.default_rng(seed)
    count = units * accelerometers
    found = {}
    for name, width in WIDTHS.items():
        draw = (_screened_normal(rng, count, width, model.sigmas)
                if model.distribution == "normal" else _uniform_ball(rng, count, width))
        found[name] = draw.reshape(units, accelerometers, width)
    return found


def scaled(standard: dict, array: AccelerometerArray, tolerances: dict) -> dict:
    """The static errors (SI) of the standard units ``standard`` under a sheet's
    ``tolerances`` (by name, SI) for the nominal ``array``: keys dp, tilt, bias, scale, cross
    as :func:`~gfimu_design.physics.witness.imperfect_readings` takes them."""

    u, w = axis_frame(array.axes)
    def across(pair):
        return pair[..., :1] * u + pair[..., 1:] * w
    tilt = tolerances["misalignment"] * across(standard["tilt"])
    real_axes = tilted_axes(np.broadcast_to(array.axes, tilt.shape), tilt)
    cross = orthogonal(tolerances["cross_axis"] * across(standard["cross"]), real_axes)
    return {"dp": tolerances["position"] * standard["dp"], "tilt": tilt,
            "bias": tolerances["bias"] * standard["bias"][..., 0],
            "scale": tolerances["scale_factor"] * standard["scale"][..., 0], "cross": cross}
