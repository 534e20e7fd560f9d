"""Calibration routes: what each way of calibrating an array leaves of the residual
misalignment ε and position error η of inequality (10), and which route a sheet calls for.

A :class:`Route` is data: the built-in table (``gfimu_design/io/catalogue/
calibration_routes.toml``, from published figures) and the user's own files in its schema
(:mod:`gfimu_design.io.calibration_routes`). Each gives the ε and η it reaches, or none where
no source gives a figure (it is then not offered as reaching that line), what limits it and
its source. Routes are listed from the least demanding; a sheet's route is the first that
reaches both its ε and η (:meth:`Routes.route_for`). Below :class:`Practice` (about 10″ of ε or 1 µm
of η) a requirement is beyond what published practice reports, and says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..physics.constants import ARCSEC_TO_RAD


@dataclass(frozen=True)
class Reach:
    """What a route reaches on one line: the SI value, its basis (V read in the source, D
    derived, U secondary) and a note."""

    value: float
    basis: str
    note: str = ""


@dataclass(frozen=True)
class Route:
    """A calibration route: the ε (rad) and η (m) it reaches (None: no published figure),
    what limits it, and its source."""

    name: str
    misalignment: Reach | None
    position: Reach | None
    limit: str
    source: str

    def reaches(self, misalignment_tol: float, position_tol: float) -> bool:
        """Whether its published figures reach a sheet's ε and η (rad, m)."""
        return (self.misalignment is not None and self.position is not None
                and self.misalignment.value <= misalignment_tol
                and self.position.value <= position_tol)


@dataclass(frozen=True)
class Practice:
    """The finest ε (rad) and η (m) published practice reports, and what the figures say."""

    misalignment: float
    position: float
    note: str


def _arcsec(value: float) -> str:
    return f"{value / ARCSEC_TO_RAD:.3g}″"


def _micrometres(value: float) -> str:
    return f"{value * 1e6:.3g} µm"


LINES = (("misalignment", "ε", _arcsec), ("position", "η", _micrometres))


def reached(route: Route) -> str:
    """What a route reaches, each figure's basis, and its source."""
    lines = [(symbol, text, getattr(route, line)) for line, symbol, text in LINES]
    return ("reaches " + ", ".join(f"{symbol} {text(reach.value)} ({BASES[reach.basis]})"
                                   for symbol, text, reach in lines)
            + f"; source: {route.source}")


BASES = {"V": "read in the source", "D": "derived from the source's data",
         "U": "from a secondary source"}
"""How a route's figure is known (the table's ``basis``)."""


@dataclass(frozen=True)
class Routes:
    """A table of routes, from the least demanding, and the limits of published practice."""

    routes: tuple[Route, ...]
    practice: Practice

    def route_for(self, misalignment_tol: float, position_tol: float) -> dict:
        """The calibration a sheet's ε and η (rad, m) call for: ``calibration_route``, the
        first route that reaches both (None where none does), and ``calibration_reason``:
        for a route, what it reaches; else, per line no route reaches, the finest any route
        reaches and whether the line is beyond published practice."""
        if not (math.isfinite(misalignment_tol) and math.isfinite(position_tol)):
            return {"calibration_route": None, "calibration_reason": "no sheet"}
        for route in self.routes:
            if route.reaches(misalignment_tol, position_tol):
                return {"calibration_route": route.name, "calibration_reason": reached(route)}
        required = {"misalignment": misalignment_tol, "position": position_tol}
        reasons = [self._unreached(line, symbol, text, required[line])
                   for line, symbol, text in LINES]
        reasons = [reason for reason in reasons if reason] or [
            "no one route reaches both ε and η: combine routes"]
        return {"calibration_route": None, "calibration_reason": "; ".join(reasons)}

    def _unreached(self, line: str, symbol: str, text, required: float) -> str:
        """Why no route reaches ``required`` on ``line`` ("" where one does)."""
        given = [(getattr(r, line).value, r.name) for r in self.routes if getattr(r, line)]
        finest = min(given, default=None)
        if finest is not None and finest[0] <= required:
            return ""
        floor = getattr(self.practice, line)
        where = (f"beyond published practice (about {text(floor)})" if required < floor
                 else f"within published practice (about {text(floor)}): a route of your "
                      "own may reach it")
        best = (f"the finest route, {finest[1]}, reaches {text(finest[0])}" if finest
                else "no route gives a figure")
        return f"{symbol} {text(required)}: {best}; {where}"
