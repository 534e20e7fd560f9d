"""Plots for reports, as inline SVG (text drawn as paths: no fonts, no files, no network).

One function per picture a reader would rather look at than read: the effective region
(Fig. 3), Ω_minmin against ΔA^max (Fig. 4), the budget against Δω* (Fig. 5), the budget split
per lever arm, and the size–cost Pareto front. Each takes the study table it draws.
"""

from __future__ import annotations

import io
import itertools
import re

import numpy as np
import pandas as pd

from ..derivation.allocation import contributions
from ..derivation.sweep import GROUP_COLUMNS
from ..derivation.tolerances import TOLERANCES
from ..physics.builtin_layouts import layout
from ..physics.constants import DEG_TO_RAD, STANDARD_GRAVITY_M_S2

_salt = itertools.count()
_METADATA = re.compile(r"\s*<metadata>.*?</metadata>", re.DOTALL)


def _figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"svg.fonttype": "path", "font.size": 9, "axes.grid": True,
                         "grid.alpha": 0.3})
    return plt.subplots(figsize=(6.4, 3.8))


def _svg(fig) -> str:
    """The figure as an SVG element (prolog, doctype and RDF metadata removed), its ids
    unique in the page."""
    import matplotlib.pyplot as plt

    out = io.StringIO()
    with plt.rc_context({"svg.hashsalt": f"gfimu-{next(_salt)}"}):
        fig.savefig(out, format="svg", bbox_inches="tight", metadata={"Date": None})
    plt.close(fig)
    text = out.getvalue()
    return _METADATA.sub("", text[text.index("<svg"):])


def omega_minmin_plot(table: pd.DataFrame) -> str:
    """Fig. 4: Ω_minmin (rad/s) against ΔA^max (m/s²)."""
    fig, ax = _figure()
    ax.plot(table.accel_error_m_s2, table.omega_minmin_rad_s, marker="o", markersize=3)
    ax.set(xlabel="accelerometer error ΔA^max, m/s²", ylabel="Ω_minmin, rad/s",
           title=f"Lowest measurable rate (6), v = {table.lever_arm_m.iloc[0]:g} m, "
                 f"{table.convention.iloc[0]} convention")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    return _svg(fig)


def region_plot(table: pd.DataFrame) -> str:
    """Fig. 3: the effective region above Ω'(Δω*) of (5), shaded, one curve per ΔA^max."""
    fig, ax = _figure()
    top = table.omega_lower_rad_s.max() * 3
    for accel, group in table.groupby("accel_error_m_s2", sort=True):
        x, y = group.rate_error_rad_s / DEG_TO_RAD, group.omega_lower_rad_s / DEG_TO_RAD
        line, = ax.plot(x, y, label=f"ΔA^max = {accel / STANDARD_GRAVITY_M_S2 * 1e6:.4g} µg")
        ax.fill_between(x, y, top / DEG_TO_RAD, color=line.get_color(), alpha=0.12)
    ax.set(xscale="log", yscale="log", xlabel="rate tolerance Δω*, °/s",
           ylabel="rate ω, °/s", ylim=(table.omega_lower_rad_s.min() / DEG_TO_RAD / 1.5,
                                       top / DEG_TO_RAD),
           title="Effective region (5): shaded, the rates measured within Δω*")
    ax.legend(loc="upper left")
    return _svg(fig)


def budget_plot(table: pd.DataFrame) -> str:
    """Fig. 5: ΔA^maxmax (m/s²) against Δω*^max (rad/s) on log–log axes, one line per ω*."""
    fig, ax = _figure()
    for omega, group in table.groupby("omega_min_rad_s", sort=True):
        ax.plot(group.rate_error_rad_s, group.accel_error_budget_m_s2,
                label=f"ω* = {omega:.4g} rad/s")
    ax.set(xscale="log", yscale="log", xlabel="rate tolerance Δω*^max, rad/s",
           ylabel="ΔA^maxmax, m/s²",
           title=f"Required accelerometer accuracy (7), v = {table.lever_arm_m.iloc[0]:g} m")
    ax.legend()
    return _svg(fig)


def _first_group(table: pd.DataFrame) -> pd.DataFrame:
    """The rows of the first ω*, Δω* and envelope of a sweep (a lever-arm series)."""
    first = table.iloc[0]
    keep = np.logical_and.reduce([np.isclose(table[c], first[c]) for c in GROUP_COLUMNS])
    return table[keep].sort_values("lever_arm_m")


def budget_split_plot(table: pd.DataFrame) -> str:
    """Stacked bars: each tolerance's share of the error, per lever arm, with the budget."""
    series = _first_group(table)
    fig, ax = _figure()
    labels = [f"{v * 1e3:.3g}" for v in series.lever_arm_m]
    parts = contributions(series).fillna(0.0)
    bottom = np.zeros(len(series))
    for name in TOLERANCES:
        ax.bar(labels, parts[name], bottom=bottom, label=name.replace("_", " "))
        bottom += parts[name].to_numpy()
    ax.plot(labels, series.accel_error_budget_m_s2, "k_", markersize=14, label="budget (7)")
    infeasible = series.status != "optimal"
    ax.plot(np.array(labels)[infeasible], series.accel_error_budget_m_s2[infeasible], "rx",
            label="infeasible")
    ax.set(yscale="log", xlabel="lever arm v, mm", ylabel="error term, m/s²",
           title=f"Budget split per lever arm ({series.combination.iloc[0]} combination)")
    ax.tick_params(axis="x", labelrotation=60)
    ax.legend(fontsize=7, ncol=2)
    return _svg(fig)


def pareto_plot(table: pd.DataFrame) -> str:
    """Size against cost: every feasible point, the Pareto front highlighted."""
    fig, ax = _figure()
    ok = table[np.isfinite(table.cost)]
    ax.scatter(ok.lever_arm_m * 1e3, ok.cost, s=10, color="0.6", label="feasible points")
    front = ok[ok.pareto].sort_values("lever_arm_m")
    ax.plot(front.lever_arm_m * 1e3, front.cost, "o-", markersize=4, label="Pareto front")
    ax.set(xscale="log", yscale="log", xlabel="lever arm v, mm", ylabel="cost",
           title="Size against cost")
    ax.legend()
    return _svg(fig)


def arrays_plot(layouts) -> str:
    """Each layout of ``layouts`` (name, lever arm in m) drawn in 3-D projection, two to a row:
    accelerometers as dots, sensing axes as arrows, each numbered at its arrow's tip (so that
    a triad's three at one point stay apart)."""
    fig, _ = _figure()
    fig.clf()
    columns = min(2, len(layouts))
    rows = -(-len(layouts) // columns)
    fig.set_size_inches(3.4 * columns, 3.3 * rows)
    for index, (name, lever_arm) in enumerate(layouts, 1):
        array = layout(name, lever_arm)
        ax = fig.add_subplot(rows, columns, index, projection="3d")
        p, e = array.positions * 1e3, array.axes * lever_arm * 1e3 * 0.45
        ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=12, color="C0", depthshade=False)
        ax.quiver(p[:, 0], p[:, 1], p[:, 2], e[:, 0], e[:, 1], e[:, 2], color="C3",
                  linewidth=1.0, arrow_length_ratio=0.3)
        for number, tip in enumerate(p + 1.25 * e, 1):
            ax.text(*tip, str(number), fontsize=6, ha="center", va="center")
        ax.scatter([0], [0], [0], marker="+", color="k")
        limit = lever_arm * 1e3 * 1.5
        ax.set(xlim=(-limit, limit), ylim=(-limit, limit), zlim=(-limit, limit),
               xlabel="x, mm", ylabel="y, mm", zlabel="z, mm")
        ax.set_title(f"{name}: {array.size} accelerometers, v = {lever_arm * 1e3:.4g} mm",
                     fontsize=8)
        ax.set_box_aspect((1, 1, 1))
        ax.locator_params(nbins=4)  # ticks that do not run into each other
        ax.tick_params(labelsize=6)
        ax.view_init(elev=22, azim=35)
    fig.subplots_adjust(left=0.02, right=0.95, bottom=0.04, top=0.95, wspace=0.25, hspace=0.2)
    return _svg(fig)


def verification_plot(table: pd.DataFrame) -> str:
    """The largest simulated rate error per bound grade and draw, against Δω*."""
    fig, ax = _figure()
    shown = table[table.draws.isin(["random", "adversarial"])]
    labels = [f"{b}\n{d}" for b, d in zip(shown.bound, shown.draws)]
    ax.bar(labels, shown.max_rate_error_rad_s / DEG_TO_RAD, color=[
        "C0" if d == "random" else "C1" for d in shown.draws])
    ax.axhline(table.rate_error_rad_s.iloc[0] / DEG_TO_RAD, color="k", linestyle="--",
               label="Δω*")
    ax.set(ylabel="largest rate error, °/s", title="Simulated worst rate error per bound grade")
    ax.legend()
    return _svg(fig)
