"""The grades of the installation bound, by name, and what follows from each (what
:mod:`.installation` and :mod:`.joint_worst_case` compute for it): a module of names and
flags only, so that building the command line's options imports nothing else. Code that
acts on a grade asks its :class:`Grade` (``GRADES[designs.bound].closed_form``), never its
name."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Grade:
    """One grade of the installation bound.

    ``closed_form``: its installation coefficients are closed-form in the envelope and affine
    in the lever arm (so the smallest feasible lever arm has a closed form, and the lever arm
    can be a design variable of the GP); ``certified``: it bounds the joint worst case over
    every state and error pattern at once, allocated by the exchange method against a
    certified search, with a witness (else it bounds each term by its own maximum and adds
    them); ``figures``: the grade whose installation coefficients (c_ε, c_η) it reports;
    ``label``: what it is, in a reader's words; ``statistical``: it bounds the fraction of
    production units that meet Δω*, not every unit (:mod:`gfimu_design.derivation.
    yield_allocation`), certified by units drawn from a production model."""

    name: str
    closed_form: bool
    certified: bool
    figures: str
    label: str
    statistical: bool = False


GRADES = {grade.name: grade for grade in (
    Grade("paper", True, False, "paper",
          "the paper's published bound (10): first order, not certified"),
    Grade("tight", True, False, "tight",
          "first order bounds, each term at its exact maximum: not certified"),
    Grade("search", False, False, "search", "first order bounds, each term at a numerically "
                                            "searched maximum (a lower bound): not certified"),
    Grade("joint", False, True, "tight",
          "certified joint worst case in the exact model, with a witness"),
    Grade("yield", False, False, "tight",
          "a fraction of production units within Δω* at every state (the yield, --yield), "
          "its 95 % lower bound certified unit by unit on units drawn from a stated model",
          statistical=True),
)}
"""Every grade by name (:mod:`gfimu_design.physics.installation`; ``joint`` is the joint worst
case of :mod:`gfimu_design.physics.joint_worst_case`, whose separate-maxima figures are
``tight``'s; ``yield`` the fraction of units of :mod:`gfimu_design.physics.unit_worst_case`)."""
YIELD_BOUND = "yield"
PROVED_BOUNDS = tuple(name for name, grade in GRADES.items() if not grade.statistical)
"""The grades ``verify`` proves by simulation: each promises every unit inside its box within
Δω*, which draws can refute. The yield grade promises a fraction, certified by units of its
own production model (``requirements --bound yield``: ``yield_lower_bound``)."""
BOUNDS = tuple(GRADES)
"""Installation-bound grades, by name."""
SEPARATE_BOUNDS = tuple(name for name, grade in GRADES.items()
                        if not (grade.certified or grade.statistical))
"""The grades that bound each term of the reading error by its own maximum."""
DEFAULT_BOUND = "joint"
"""The grade a request gets when it names none: the certified joint sheet, the one to buy
against, wherever it is defined (:func:`default_bound`)."""
VERIFIED_BOUNDS = (DEFAULT_BOUND, *SEPARATE_BOUNDS)
"""The grades ``verify`` allocates and proves where none are named (the certified one first;
the separate ones alone with a root-sum-square combination: :func:`verified_bounds`)."""


def verified_bounds(combination: str) -> tuple[str, ...]:
    """The grades a verification of a ``combination`` proves where none are named:
    VERIFIED_BOUNDS for a worst case, SEPARATE_BOUNDS for a root-sum-square one (the joint
    grade is a worst case)."""
    return VERIFIED_BOUNDS if combination == "worst" else SEPARATE_BOUNDS

PAPER_BOUND = "paper"
"""The grade where the joint one is not defined (a root-sum-square combination, which is not
a worst case; the lever arm as a design variable, a closed-form grade's GP), of a ``sweep``
(a grid of up to 10^7 points, in closed form at millions of points a second; ``--bound
joint`` certifies every point at a few points a second), and of the commands that evaluate
the paper's relations (``budget``, ``installation``)."""


def default_bound(combination: str, closed_form: bool = False) -> str:
    """The grade of a request that names none: DEFAULT_BOUND, or PAPER_BOUND with a
    root-sum-square ``combination`` or where the request wants a ``closed_form`` grade (the
    lever arm as a design variable)."""
    if combination != "worst" or closed_form:
        return PAPER_BOUND
    return DEFAULT_BOUND


JOINT_SWEEP_SECONDS = 60.0
JOINT_SWEEP_POINT_SECONDS = 2.0
"""The longest a sweep of the default grade is let take (s), at JOINT_SWEEP_POINT_SECONDS a
point: ten times the built-in design's JOINT_DEFAULT_SECONDS, since a sweep's grid reaches
small lever arms and low rates, near the edge of feasibility, where the exchange iterates
(a 111-point grid of 5–200 mm and 1–3 rev/s had not finished after 4 min on 2 workers:
more than 4 s a point; up to 87 s a point at large angular accelerations). A grid
whose joint sheets would take longer falls back to PAPER_BOUND, and says so."""


def sweep_bound(combination: str, points: int) -> tuple[str, str]:
    """The grade of a sweep that names none, and why where it is not DEFAULT_BOUND: the
    joint grade where its grid's points would take at most JOINT_SWEEP_SECONDS at
    JOINT_SWEEP_POINT_SECONDS a point (30 points), else the paper grade (as with a
    root-sum-square ``combination``, which has no worst case to certify)."""
    if combination != "worst":
        return PAPER_BOUND, ""
    seconds = points * JOINT_SWEEP_POINT_SECONDS
    if seconds <= JOINT_SWEEP_SECONDS:
        return DEFAULT_BOUND, ""
    return PAPER_BOUND, (f"the joint grade (the default) would take about {seconds:,.0f} s for "
                         f"these {points:,} points (about {JOINT_SWEEP_POINT_SECONDS:g} s a "
                         "point, more at large angular accelerations): the paper grade "
                         "instead (--bound joint to insist)")


YIELD_DEFAULT_SECONDS = 4.5
"""How long one yield allocation of the built-in design takes (s), as ``--help`` says: 4.49 s
measured on a 2-core AMD EPYC (docs/performance.md; 3.85 s in a quieter run), certified on
4,385 units; the joint allocation of the same point took 0.20 s in that run."""
JOINT_DEFAULT_SECONDS = 0.2
"""How long one joint allocation of the built-in design takes (s), as ``--help`` says:
0.20 s measured on an idle 2-core AMD EPYC (docs/performance.md), 5,184 boxes; the whole
``requirements`` command 1.0 s with its imports."""
