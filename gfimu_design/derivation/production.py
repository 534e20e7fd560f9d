"""A production model: how the static errors of built units spread inside a sheet's box.

Each line of the sheet says what its tolerance is (its ``spec``):

``3sigma`` (the default, yield model ``normal``)
    a ±3σ limit of a normal spread: 99.73 % of parts fall inside it;
``95%``
    a 95 % figure: 95 % of parts fall inside it;
``max``
    a guaranteed maximum (yield model ``uniform``): every part inside, spread flat over the
    box (±t; the tilt and the cross-axis vector over their discs, the position error over
    its ball).

A vector error's tolerance is a limit of its **length**, so the stated coverage holds for
the length: a tilt and a cross-axis vector (2-D) and a position error (3-D), normal with σ
per component, fall inside t with the probability of the Rayleigh and Maxwell laws,
``P(|x| ≤ t) = P(χ²_w ≤ (t/σ)²)``; σ is chosen so that this is the coverage (σ = t/3 for a
scalar at 3σ, t/3.44 for a tilt, t/3.76 for a position error: :func:`unit_sigma`). Before,
σ = t/3 per component left only 98.9 % of tilts and 97.1 % of position errors inside a
"±3σ" line.

A part with any error outside its box is screened out and replaced, as a vendor screens
out-of-spec parts: every unit drawn is legal for the sheet. ``screened_fraction`` says how
many units an unscreened production would have had outside the box (0 for guaranteed
maxima): the yield certified is of the screened units.

Errors shared within a lot: ``correlation`` ρ of a line (default 0, independent) splits
each part's error into a lot part, common to every accelerometer of a unit, and its own,
``√ρ·L + √(1−ρ)·E`` with L and E of the line's σ (a lot offset outside the box is drawn
again; an out-of-spec part is replaced by another of the same lot). Only normal lines take
one. The model is written ``normal`` or ``uniform`` (every line's spec), then, comma-
separated, ``LINE=SPEC`` and ``LINE correlation=ρ`` (:func:`parse_model`), e.g.
``"normal, position=max, bias=95%, bias correlation=0.5"``.

Draws are made at unit tolerance (:func:`standard_units`) and scaled by a sheet
(:func:`scaled`): the same seed gives the same units, in proportion, for every sheet (common
random numbers). Noise is not drawn: it takes its worst sign at k·σ, as in the joint grade.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..physics.array import AccelerometerArray, axis_frame, tilted_axes
from ..physics.witness import orthogonal
from .choices import DEFAULT_FRACTION, DISTRIBUTIONS

DEFAULT_SIGMAS = 3.0
MAX_FRACTION = 0.9999
"""The largest yield asked: its certification draws about 125,000 units (40 s here)."""
LINE_SPECS = {"3sigma": math.erf(3.0 / math.sqrt(2.0)), "95%": 0.95, "max": 1.0}
"""What a line's tolerance may be, and the share of parts inside it."""
DEFAULT_SPEC = {"normal": "3sigma", "uniform": "max"}
ERRORS = {"bias": ("bias", 1), "scale_factor": ("scale", 1), "cross_axis": ("cross", 2),
          "misalignment": ("tilt", 2), "position": ("dp", 3)}
"""Each drawn line: the key of its error (as witnesses name them) and its scalars."""
SCREEN_UNITS = 20_000
"""Units an unscreened production is drawn with, to count its screened fraction where lots
share errors (independent lines have it in closed form)."""


@dataclass(frozen=True)
class ProductionModel:
    """The yield asked (``fraction`` of units that must meet Δω* at every state) and how the
    errors spread: every line's spec from ``distribution`` (normal: a ±3σ limit; uniform: a
    guaranteed maximum), ``specs`` per line where it differs, and the lot ``correlation`` of
    each line that shares errors within a unit (module docstring)."""

    fraction: float = DEFAULT_FRACTION
    distribution: str = "normal"
    specs: dict[str, str] = field(default_factory=dict)
    correlation: dict[str, float] = field(default_factory=dict)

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
        for line, spec in self.specs.items():
            if line not in ERRORS or spec not in LINE_SPECS:
                raise InputError("yield_model", f"LINE=SPEC with LINE one of "
                                                f"{', '.join(ERRORS)} and SPEC one of "
                                                f"{', '.join(LINE_SPECS)}", f"{line}={spec}")
        for line, rho in self.correlation.items():
            if line not in ERRORS or not (0.0 <= rho < 1.0) or self.spec(line) == "max":
                raise InputError("yield_model", "LINE correlation=ρ with LINE a normal line "
                                                f"({', '.join(ERRORS)}) and 0 <= ρ < 1",
                                 f"{line} correlation={rho}")

    def spec(self, line: str) -> str:
        """What the tolerance of ``line`` is: 3sigma, 95% or max."""
        return self.specs.get(line, DEFAULT_SPEC[self.distribution])

    def sigma(self, line: str) -> float | None:
        """σ of each scalar of ``line``'s error at unit tolerance (None for a maximum)."""
        spec = self.spec(line)
        return None if spec == "max" else unit_sigma(ERRORS[line][1], LINE_SPECS[spec])

    def screened_fraction(self, accelerometers: int, seed=0) -> float:
        """The share of units an unscreened production would have outside the sheet's box:
        ``1 − Π_lines coverage^n`` for independent lines, counted on SCREEN_UNITS drawn
        where lots share errors."""
        if not any(self.correlation.values()):
            inside = math.prod(LINE_SPECS[self.spec(line)] for line in ERRORS)
            return 1.0 - inside**accelerometers
        rng = np.random.default_rng(seed)
        outside = np.zeros(SCREEN_UNITS, dtype=bool)
        for line in ERRORS:
            if self.spec(line) == "max":
                continue
            draw = self.normal_draws(rng, line, SCREEN_UNITS, accelerometers, screen=False)
            outside |= np.any(np.linalg.norm(draw, axis=-1) > 1.0, axis=-1)
        return float(np.mean(outside))

    def normal_draws(self, rng, line: str, units: int, accelerometers: int,
                    screen: bool = True) -> np.ndarray:
        """Draws (units, accelerometers, width) of a normal line: a lot part per unit and
        each part's own (module docstring), each part screened to length ≤ 1 if ``screen``."""
        width, sigma = ERRORS[line][1], self.sigma(line) or 0.0
        rho = self.correlation.get(line, 0.0)
        lot = (_screened_normal(rng, units, width, sigma) if rho else np.zeros((units, width)))
        own = rng.normal(scale=sigma, size=(units, accelerometers, width))
        draw = math.sqrt(rho) * lot[:, None, :] + math.sqrt(1.0 - rho) * own
        while screen and np.any(bad := np.linalg.norm(draw, axis=-1) > 1.0):
            fresh = rng.normal(scale=sigma, size=(int(bad.sum()), width))
            base = lot[np.nonzero(bad)[0]]
            draw[bad] = math.sqrt(rho) * base + math.sqrt(1.0 - rho) * fresh
        return draw

    def record(self) -> dict:
        """The model as the JSON records it (``yield_model``)."""
        specs = {line: self.spec(line) for line in ERRORS}
        words = {"3sigma": "a ±3σ limit", "95%": "a 95 % figure", "max": "a guaranteed maximum"}
        lines = "; ".join(f"{line.replace('_', ' ')} {words[spec]}"
                          + (f", lot correlation {self.correlation[line]:g}"
                             if self.correlation.get(line) else "")
                          for line, spec in specs.items())
        return {"distribution": self.distribution, "specs": specs,
                "coverage": {line: LINE_SPECS[spec] for line, spec in specs.items()},
                "sigma_per_tolerance": {line: self.sigma(line) for line in ERRORS},
                "correlation": {line: self.correlation.get(line, 0.0) for line in ERRORS},
                "independent": not any(self.correlation.values()), "screened": True,
                "noise": "k·σ, worst sign",
                "text": f"each line's tolerance: {lines} (a vector error's length; normal "
                        "spreads, a maximum flat); a part outside its box screened out and "
                        "replaced; noise at k·σ of worst sign"}


def parse_model(text: str, fraction: float = DEFAULT_FRACTION) -> ProductionModel:
    """The production model written ``normal`` or ``uniform``, then ``LINE=SPEC`` and
    ``LINE correlation=ρ`` items, comma-separated (module docstring); InputError naming
    ``yield_model`` where it is not."""
    first, *items = [item.strip() for item in str(text).split(",")]
    specs: dict[str, str] = {}
    correlation: dict[str, float] = {}
    for item in items:
        name, equals, value = (part.strip() for part in item.partition("="))
        line, _, what = name.partition(" ")
        if not equals or what not in ("", "correlation"):
            raise InputError("yield_model", "normal or uniform, then LINE=SPEC or LINE "
                                            "correlation=ρ items, e.g. 'normal, position=max, "
                                            "bias correlation=0.5'", item)
        if what:
            try:
                correlation[line] = float(value)
            except ValueError:
                raise InputError("yield_model", "a correlation ρ from 0 to below 1",
                                 item) from None
        else:
            specs[line] = value
    return ProductionModel(fraction, first, specs, correlation)


def unit_sigma(width: int, coverage: float) -> float:
    """σ per component of a normal vector of ``width`` components whose length is at most 1
    with probability ``coverage``: ``P(χ²_w ≤ 1/σ²) = coverage`` (1/3 for a scalar at
    99.73 %; Rayleigh for 2, Maxwell for 3)."""
    from scipy.special import gammaincinv

    return 1.0 / math.sqrt(2.0 * float(gammaincinv(width / 2.0, coverage)))


def _screened_normal(rng, count: int, width: int, sigma: float) -> np.ndarray:
    """``count`` draws (count, width) of a normal vector of σ = ``sigma``, screened to
    length ≤ 1."""
    found = np.empty((0, width))
    while len(found) < count:
        draw = rng.normal(scale=sigma, size=(2 * (count - len(found)) + 16, width))
        found = np.vstack([found, draw[np.linalg.norm(draw, axis=-1) <= 1.0]])
    return found[:count]


def _uniform_ball(rng, count: int, width: int) -> np.ndarray:
    """``count`` points uniform in the unit ball of dimension ``width``."""
    direction = rng.normal(size=(count, width))
    direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
    return direction * rng.uniform(size=(count, 1)) ** (1.0 / width)


def standard_units(model: ProductionModel, units: int, accelerometers: int,
                   seed) -> dict[str, np.ndarray]:
    """``units`` units of ``accelerometers`` drawn at unit tolerance: per error of ERRORS an
    array (units, accelerometers, width), each error's length at most 1."""
    rng = np.random.default_rng(seed)
    found = {}
    for line, (name, width) in ERRORS.items():
        if model.spec(line) == "max":
            draw = _uniform_ball(rng, units * accelerometers, width)
            found[name] = draw.reshape(units, accelerometers, width)
        else:
            found[name] = model.normal_draws(rng, line, units, accelerometers)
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
