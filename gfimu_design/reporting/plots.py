"""Plots for reports, as inline SVG (text drawn as paths: no fonts, no files, no network).

One function per picture a reader would rather look at than read: the effective region
(Fig. 3), Ω_minmin against ΔA^max (Fig. 4), the budget against Δω* (Fig. 5), the budget split
per lever arm, the size–cost Pareto front, the feasibility map of a two-quantity sweep, the
Allan deviation of a bench log, and a yield sheet's yield curve and contributors.
Each takes the study table it draws, and draws in the datasheet units its table shows (°/s,
mm, and g, mg or µg as the values' size asks).
"""

from __future__ import annotations

import functools
import io
import itertools
import re

import numpy as np
import pandas as pd

from ..derivation.allocation_table import contributions
from ..derivation.choices import ACCEPTED
from ..derivation.sweep import GROUP_COLUMNS
from ..derivation.tolerances import TOLERANCE_KEYS, TOLERANCES
from ..io.columns import COLUMNS
from ..io.units import ACCELERATION, Kind, datasheet, datasheet_unit
from ..physics.constants import DEG_TO_RAD

_salt = itertools.count()
_METADATA = re.compile(r"\s*<metadata>.*?</metadata>", re.DOTALL)


STYLE = {"svg.fonttype": "path", "font.size": 9, "axes.grid": True, "grid.alpha": 0.3,
         "text.parse_math": False}
"""The reports' own matplotlib settings, over matplotlib's defaults (not a ``matplotlibrc``
of the user's or of the current folder: a report looks the same wherever it is made, and
``text.usetex`` there cannot break it); no text is read as mathtext (the tool's labels use
none, and a name a user typed, such as an axis header '$\\frac{a$', is drawn as written)."""


def _styled(draw):
    """A plot function drawn with matplotlib's default style and STYLE from its figure to
    its SVG, whatever the settings outside (restored after)."""
    @functools.wraps(draw)
    def styled(*args, **kwargs):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        with plt.style.context("default"), plt.rc_context(STYLE):
            return draw(*args, **kwargs)
    return styled


def _figure():
    import matplotlib.pyplot as plt

    return plt.subplots(figsize=(6.4, 3.8))


def _plain_log_ticks(fig) -> None:
    """Log axes labelled in plain numbers ("0.1", "1000"): matplotlib's log labels are
    mathtext ("$\\mathdefault{10^{3}}$"), which STYLE does not parse (it would print so)."""
    from matplotlib.ticker import FuncFormatter

    for ax in fig.axes:
        for axis, scale in ((ax.xaxis, ax.get_xscale()), (ax.yaxis, ax.get_yscale())):
            if scale == "log":
                axis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
                axis.set_minor_formatter(FuncFormatter(functools.partial(_minor_label, axis)))


def _minor_label(axis, value: float, _position) -> str:
    """A log axis's minor tick labelled (2 and 5 of each decade) only where the axis spans
    less than two decades (else its decades say enough)."""
    low, high = sorted(axis.get_view_interval())
    narrow = low > 0 and np.log10(high / low) < 2.0
    leading = round(value / 10.0 ** np.floor(np.log10(value)), 6) if value > 0 else 0
    return f"{value:g}" if narrow and leading in (2.0, 5.0) else ""


def _svg(fig) -> str:
    """The figure as an SVG element (prolog, doctype and RDF metadata removed), its ids
    unique in the page, its log axes in plain numbers."""
    import matplotlib.pyplot as plt

    _plain_log_ticks(fig)
    out = io.StringIO()
    with plt.rc_context({"svg.hashsalt": f"gfimu-{next(_salt)}"}):
        fig.savefig(out, format="svg", bbox_inches="tight", metadata={"Date": None})
    plt.close(fig)
    text = out.getvalue()
    return _METADATA.sub("", text[text.index("<svg"):])


def _unit(values, kind: Kind) -> tuple[str, float]:
    """The datasheet unit (label, SI value of one) in which the tables show most ``values``."""
    values = np.abs(np.asarray(values, dtype=float))
    values = values[np.isfinite(values) & (values > 0)]
    return datasheet_unit(float(np.median(values)) if values.size else 0.0, kind)


@_styled
def allan_plot(axes: dict) -> str:
    """The overlapping Allan deviation of each axis of a bench log (axis name -> its
    :func:`~gfimu_design.derivation.characterization.characterize` figures, SI), log-log in
    the datasheet unit the values ask for: each deviation with its 68.3 % confidence bar,
    and the lines fitted to it — white noise N/√(2τ) (slope −½), the bias-instability floor
    0.664·B (flat; dotted where B is an upper bound) and the bias random walk K·√(τ/3)
    (slope +½) where the curve shows one."""
    from ..derivation.characterization import BOUND, FLICKER_FACTOR

    fig, ax = _figure()
    unit, per = _unit(np.concatenate([f["allan_deviation"] for f in axes.values()]),
                      ACCELERATION)
    for name, f in axes.items():
        taus, dev = np.asarray(f["taus_s"]), np.asarray(f["allan_deviation"])
        bars = np.vstack([dev - f["allan_low"], f["allan_high"] - dev]) / per
        drawn = ax.errorbar(taus, dev / per, yerr=bars, marker="o", markersize=3, capsize=2,
                            linestyle="none", label=f"{name}")
        colour = drawn[0].get_color()
        ax.loglog(taus, f["noise_density_m_s2_per_rthz"] / np.sqrt(2 * taus) / per,
                  color=colour, linewidth=0.8, linestyle="--")
        if f["bias_instability_m_s2"] is not None:
            ax.axhline(FLICKER_FACTOR * f["bias_instability_m_s2"] / per, color=colour,
                       linewidth=0.8,
                       linestyle=":" if f["bias_instability_status"] == BOUND else "-.")
        if f["bias_random_walk_m_s2_per_rts"] is not None:
            ax.loglog(taus, f["bias_random_walk_m_s2_per_rts"] * np.sqrt(taus / 3) / per,
                      color=colour, linewidth=0.8, linestyle=(0, (5, 2, 1, 2)))
    ax.set_ylim(0.5 * min(np.min(f["allan_low"]) for f in axes.values()) / per,
                2.0 * max(np.max(f["allan_high"]) for f in axes.values()) / per)
    ax.set(xlabel="averaging time τ, s", ylabel=f"Allan deviation, {unit}",
           title="Allan deviation (68 % bars); fitted: − − N/√(2τ), −· 0.664·B, "
                 "−·· K·√(τ/3)")
    ax.legend()
    return _svg(fig)


@_styled
def omega_minmin_plot(table: pd.DataFrame) -> str:
    """Fig. 4: Ω_minmin against ΔA^max."""
    fig, ax = _figure()
    accel, per = _unit(table.accel_error_m_s2, ACCELERATION)
    ax.plot(table.accel_error_m_s2 / per, table.omega_minmin_rad_s / DEG_TO_RAD, marker="o",
            markersize=3)
    ax.set(xlabel=f"accelerometer error ΔA^max, {accel}", ylabel="Ω_minmin, °/s",
           title=f"Lowest measurable rate (6), v = {table.lever_arm_m.iloc[0] * 1e3:g} mm, "
                 f"{table.convention.iloc[0]} convention")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    return _svg(fig)


@_styled
def region_plot(table: pd.DataFrame) -> str:
    """Fig. 3: the effective region above Ω'(Δω*) of (5), shaded, one curve per ΔA^max."""
    fig, ax = _figure()
    top = table.omega_lower_rad_s.max() * 3
    accel_unit, per = _unit(table.accel_error_m_s2, ACCELERATION)
    for accel, group in table.groupby("accel_error_m_s2", sort=True):
        x, y = group.rate_error_rad_s / DEG_TO_RAD, group.omega_lower_rad_s / DEG_TO_RAD
        line, = ax.plot(x, y, label=f"ΔA^max = {accel / per:.4g} {accel_unit}")
        ax.fill_between(x, y, top / DEG_TO_RAD, color=line.get_color(), alpha=0.12)
    ax.set(xscale="log", yscale="log", xlabel="rate tolerance Δω*, °/s",
           ylabel="rate ω, °/s", ylim=(table.omega_lower_rad_s.min() / DEG_TO_RAD / 1.5,
                                       top / DEG_TO_RAD),
           title="Effective region (5): shaded, the rates measured within Δω*")
    ax.legend(loc="upper left")
    return _svg(fig)


@_styled
def budget_plot(table: pd.DataFrame) -> str:
    """Fig. 5: ΔA^maxmax against Δω*^max on log–log axes, one line per ω*."""
    fig, ax = _figure()
    accel, per = _unit(table.accel_error_budget_m_s2, ACCELERATION)
    for omega, group in table.groupby("omega_min_rad_s", sort=True):
        ax.plot(group.rate_error_rad_s / DEG_TO_RAD, group.accel_error_budget_m_s2 / per,
                label=f"ω* = {omega / DEG_TO_RAD:.4g} °/s")
    ax.set(xscale="log", yscale="log", xlabel="rate tolerance Δω*^max, °/s",
           ylabel=f"ΔA^maxmax, {accel}",
           title=f"Required accelerometer accuracy (7), v = {table.lever_arm_m.iloc[0] * 1e3:g}"
                 " mm")
    ax.legend()
    return _svg(fig)


def _first_group(table: pd.DataFrame) -> pd.DataFrame:
    """The rows of the first ω*, Δω* and envelope of a sweep (a lever-arm series)."""
    first = table.iloc[0]
    keep = np.logical_and.reduce([np.isclose(table[c], first[c]) for c in GROUP_COLUMNS])
    return table[keep].sort_values("lever_arm_m")


@_styled
def budget_split_plot(table: pd.DataFrame) -> str:
    """Stacked bars: each tolerance's share of the error, per lever arm, with the budget."""
    series = _first_group(table)
    fig, ax = _figure()
    labels = [f"{v * 1e3:.3g}" for v in series.lever_arm_m]
    accel, per = _unit(series.accel_error_budget_m_s2, ACCELERATION)
    parts = contributions(series).fillna(0.0) / per
    bottom = np.zeros(len(series))
    for name in TOLERANCES:
        ax.bar(labels, parts[name], bottom=bottom, label=name.replace("_", " "))
        bottom += parts[name].to_numpy()
    ax.plot(labels, series.accel_error_budget_m_s2 / per, "k_", markersize=14,
            label="budget (7)")
    infeasible = series.status != "optimal"
    ax.plot(np.array(labels)[infeasible], series.accel_error_budget_m_s2[infeasible] / per,
            "rx", label="infeasible")
    ax.set(yscale="log", xlabel="lever arm v, mm", ylabel=f"error term, {accel}",
           title=f"Budget split per lever arm ({series.combination.iloc[0]} combination)")
    ax.tick_params(axis="x", labelrotation=60)
    ax.legend(fontsize=7, ncol=2)
    return _svg(fig)


MAX_CURVES = 8  # Pareto fronts drawn in one plot; more groups are thinned evenly


def varying(table: pd.DataFrame) -> list[str]:
    """The group columns (ω*, Δω*, the envelope) that vary across a sweep ``table``."""
    return [column for column in GROUP_COLUMNS if table[column].nunique() > 1]


def _group_label(row: pd.Series, columns: list[str]) -> str:
    """E.g. ``ω* = 720 °/s``: each varying column of a group by its symbol, in datasheet units."""
    return ", ".join(f"{COLUMNS[c][0].split()[-1]} = {datasheet(float(row[c]), COLUMNS[c][1])}"
                     for c in columns)


@_styled
def pareto_plot(table: pd.DataFrame) -> str:
    """Size against cost: every feasible point in grey and, for each group of equal ω*, Δω*
    and envelope, its own Pareto front (at most MAX_CURVES of them, evenly chosen)."""
    fig, ax = _figure()
    ok = table[np.isfinite(table.cost)]
    ax.scatter(ok.lever_arm_m * 1e3, ok.cost, s=8, color="0.75", label="feasible points")
    columns = varying(ok)
    groups = list(ok.groupby(columns, sort=True)) if columns else [(None, ok)]
    chosen = np.unique(np.linspace(0, len(groups) - 1, min(len(groups), MAX_CURVES)).round())
    for index in chosen.astype(int):
        group = groups[index][1]
        front = group[group.pareto].sort_values("lever_arm_m")
        ax.plot(front.lever_arm_m * 1e3, front.cost, "o-", markersize=3,
                label=_group_label(group.iloc[0], columns) if columns else "Pareto front")
    shown = "" if len(chosen) == len(groups) else f" ({len(chosen)} of {len(groups)} groups)"
    ax.set(xscale="log", yscale="log", xlabel="lever arm v, mm", ylabel="cost",
           title=f"Size against cost: the Pareto front of each group{shown}")
    ax.legend(fontsize=7)
    return _svg(fig)


@_styled
def feasibility_map(table: pd.DataFrame, column: str) -> str:
    """A two-quantity sweep (the lever arm and ``column``): where the requirement is
    feasible, and the smallest feasible lever arm for each value of ``column``."""
    fig, ax = _figure()
    label, kind = COLUMNS[column]
    assert kind is not None, f"a swept quantity has a kind ({column})"
    unit, per = _unit(table[column], kind)
    feasible = table.status.isin(ACCEPTED).to_numpy()
    x, y = table.lever_arm_m * 1e3, table[column] / per
    ax.scatter(x[feasible], y[feasible], s=10, marker="o", color="C2", label="feasible")
    ax.scatter(x[~feasible], y[~feasible], s=12, marker="x", color="C3", label="infeasible")
    smallest = table[feasible].groupby(column).lever_arm_m.min()
    ax.plot(smallest.to_numpy() * 1e3, smallest.index / per, "k-", linewidth=1,
            label="smallest feasible lever arm")
    ax.set(xscale="log", xlabel="lever arm v, mm", ylabel=f"{label}, {unit}",
           title=f"Feasibility over lever arm and {label}")
    ax.legend(fontsize=7)
    return _svg(fig)


@_styled
def arrays_plot(layouts) -> str:
    """Each of ``layouts`` (name, AccelerometerArray) drawn in 3-D projection, two to a row:
    accelerometers as dots, sensing axes as arrows, each numbered at its arrow's tip (so that
    a triad's three at one point stay apart)."""
    fig, _ = _figure()
    fig.clf()
    columns = min(2, len(layouts))
    rows = -(-len(layouts) // columns)
    fig.set_size_inches(3.4 * columns, 3.3 * rows)
    for index, (name, array) in enumerate(layouts, 1):
        lever_arm = array.lever_arm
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


@_styled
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


@_styled
def yield_curve_plot(curve: dict, rate_error: float, fraction: float) -> str:
    """The yield of a sheet against Δω (the fraction of its certified units proved within
    each), with the Δω* it was allocated for and the yield P asked."""
    fig, ax = _figure()
    ax.plot(np.asarray(curve["rate_error_rad_s"]) / DEG_TO_RAD,
            100.0 * np.asarray(curve["yield"]), color="C0", drawstyle="steps-post")
    ax.axvline(rate_error / DEG_TO_RAD, color="k", linestyle="--", label="Δω*")
    ax.axhline(100.0 * fraction, color="C1", linestyle=":", label=f"P = {fraction:.2%}")
    ax.set(xlabel="rate tolerance Δω, °/s", ylabel="units within Δω, %",
           title="Yield of the sheet against the rate tolerance")
    ax.legend()
    return _svg(fig)


@_styled
def contributors_plot(shares: list[dict], xlabel: str = "share of the change of ω_j² at the "
                      "failing units' worst states, %",
                      title: str = "What the failures come from") -> str:
    """Each tolerance's share, ranked, with its percentage (a tolerance analyst's Pareto
    chart): of the failures by default."""
    fig, ax = _figure()
    labels = [COLUMNS[TOLERANCE_KEYS[entry["tolerance"]]][0] for entry in shares][::-1]
    values = [100.0 * entry["share"] for entry in shares][::-1]
    bars = ax.barh(labels, values, color="C0")
    ax.bar_label(bars, labels=[f"{value:.1f} %" for value in values], padding=3)
    ax.set_xlim(0, max(values + [1.0]) * 1.18)
    ax.set(xlabel=xlabel, title=title)
    return _svg(fig)


RATES_WINDOW_S = 10.0
"""The stretch of a rotating phase the rates plot shows (a hand's turns are seen one by one)."""


def _longest_run(mask: np.ndarray) -> slice:
    """The longest run of True in ``mask`` (all of it where there is none)."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    if not len(edges):
        return slice(None)
    starts, stops = edges[::2], edges[1::2]
    longest = int(np.argmax(stops - starts))
    return slice(int(starts[longest]), int(stops[longest]))


@_styled
def rates_plot(t, found: dict) -> str:
    """A recording's rate from its accelerometers (the estimator's and the rigid-body fit's)
    beside its gyroscopes' (|ω|, °/s, over time; where a gyroscope saturates, shaded), and
    below, the error of |ω| against the gyroscopes with the estimator's predicted 3σ band
    and the fit's own (``found``: :func:`~gfimu_design.derivation.array_rates.array_rates`);
    over the first RATES_WINDOW_S of the longest stretch with no still pose (the rotating
    phase: every sample of it is in rates.csv)."""
    import matplotlib.pyplot as plt

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6.4, 5.2), sharex=True)
    phase = _longest_run(np.isfinite(found["rigid_omega"][:, 0]))  # the rotating phase
    start = phase.start or 0
    shown = slice(start, start + int(np.searchsorted(t[start:], t[start] + RATES_WINDOW_S)))
    t, found = t[shown], {key: None if value is None or np.ndim(value) == 0 else value[shown]
                          for key, value in found.items() if key != "summary"}
    reference = found["reference"]
    for key, label in (("omega", "estimator (2), accelerometers alone"),
                       ("rigid_omega", "rigid-body fit, accelerometers alone")):
        top.plot(t, np.linalg.norm(found[key], axis=1) / DEG_TO_RAD, linewidth=0.6,
                 label=label)
    if reference is not None:
        top.plot(t, np.linalg.norm(reference, axis=1) / DEG_TO_RAD, linewidth=0.6,
                 label="gyroscopes")
        top.fill_between(t, 0, 1, where=found["saturated"], transform=top.get_xaxis_transform(),
                         color="0.85", label="a gyroscope saturated")
        size = np.linalg.norm(reference, axis=1)
        for key, band_key, label in (("omega", "sigma", "estimator (2)"),
                                     ("rigid_omega", "rigid_sigma", "rigid-body fit")):
            error = (np.linalg.norm(found[key], axis=1) - size) / DEG_TO_RAD
            line, = bottom.plot(t, error, linewidth=0.4, label=f"{label}: |ω| error")
            band = 3 * np.nan_to_num(np.max(found[band_key], axis=1)) / DEG_TO_RAD
            bottom.fill_between(t, -band, band, color=line.get_color(), alpha=0.15,
                                label=f"{label}: ±3σ")
        spread = np.percentile(np.abs(np.linalg.norm(found["omega"], axis=1) - size), 99)
        bottom.set_ylim(-1.5 * spread / DEG_TO_RAD, 1.5 * spread / DEG_TO_RAD)
        bottom.legend(fontsize=7, ncol=2)
    top.set(ylabel="|ω|, °/s", title="The rate from the accelerometers alone")
    bottom.set(xlabel="time, s", ylabel="error, °/s")
    top.legend(fontsize=7)
    return _svg(fig)
