"""Matplotlib figures of the vehicle physics (traction characteristic, a(v) curves) and of the
fitted limits: the paper's Figs. 2-8, drawn by ``maxaccel plot`` (dynamics.commands.plot)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from numpy.typing import ArrayLike, NDArray  # noqa: E402

from dynamics.limits import AccelerationLimits  # noqa: E402
from dynamics.physics.powertrain import traction_characteristic  # noqa: E402
from dynamics.sim.manoeuvre import SpeedUpResult  # noqa: E402
from dynamics.vehicle.params import Vehicle  # noqa: E402


def plot_traction(ax: plt.Axes, vehicle: Vehicle, slope_deg: float, load_kg: float) -> None:
    """Traction characteristic F_n(v) per gear, its envelope and the driving resistance (paper Fig. 2)."""
    tc = traction_characteristic(vehicle, slope_deg, load_kg)
    v_kmh = tc.v_mps * 3.6
    for g, force in enumerate(tc.force_per_gear_n):
        ax.plot(v_kmh, force / 1000.0, lw=1.0, label=f"gear {g + 1}")
    ax.plot(v_kmh, tc.envelope_n / 1000.0, "k--", lw=1.5, label="envelope")
    ax.plot(v_kmh, tc.resistance_n / 1000.0, "r:", lw=1.5, label=f"resistance ({slope_deg:g}°)")
    ax.set_xlabel("v [km/h]")
    ax.set_ylabel("F_n [kN]")
    ax.set_title(f"{vehicle.name}: traction characteristic")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)


def plot_acceleration(ax: plt.Axes, results: Sequence[SpeedUpResult], labels: Sequence[str]) -> None:
    """Acceleration a(v) during the speed-up, shift samples greyed out."""
    for result, label in zip(results, labels, strict=True):
        s = result.series
        v = s["v_mps"] * 3.6
        a = np.where(s["shift_in_progress"], np.nan, s["a_mps2"])
        ax.plot(v, a, lw=1.2, label=label)
    ax.set_xlabel("v [km/h]")
    ax.set_ylabel("a [m/s²]")
    ax.set_title("maximal acceleration along speed")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)


def plot_speed_up(vehicles: Sequence[Vehicle], results: Sequence[SpeedUpResult], slope_deg: float,
                  load_kg: float, out: Path) -> None:
    """One row per vehicle: traction characteristic | a(v). Writes a PNG."""
    fig, axes = plt.subplots(len(vehicles), 2, figsize=(11, 4 * len(vehicles)), squeeze=False)
    for row, (vehicle, result) in enumerate(zip(vehicles, results, strict=True)):
        plot_traction(axes[row, 0], vehicle, slope_deg, load_kg)
        plot_acceleration(axes[row, 1], [result], [f"{vehicle.name}, {slope_deg:g}°, {load_kg:g} kg"])
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


# --------------------------------------------------------------------------------------------------
# The paper's Figs. 2-8 (``maxaccel plot``). Figure-level functions return the Figure; the command
# saves it with :func:`save_figure`. Speeds of the a(v) and surface figures are in m/s, as in the
# paper's Figs. 6-8 and the fitted coefficient files; the traction characteristic (Fig. 2) is in km/h.
# --------------------------------------------------------------------------------------------------

#: line styles cycled by the a(v) curves, so curves stay distinguishable in greyscale
_LINESTYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1)), (0, (1, 1)))


@dataclass(frozen=True)
class AccelerationCurve:
    """One a(v) curve: speed ``v_mps`` [m/s] and acceleration ``a_mps2`` [m/s²], equal length.
    NaN entries break the line (gear shifts). ``markers`` draws the points (database samples)."""

    label: str
    v_mps: NDArray[np.float64]
    a_mps2: NDArray[np.float64]
    markers: bool = False


def curve_from_speed_up(result: SpeedUpResult, label: str, settle_s: float = 0.2) -> AccelerationCurve:
    """a(v) of a simulated speed-up. Time steps during a gear shift, and for ``settle_s`` [s] after
    it ends (the driveline oscillation, as in the sampling rule of dynamics.sim.sampling), become NaN."""
    s = result.series
    t = np.asarray(s["t_s"], dtype=np.float64)
    shift = np.asarray(s["shift_in_progress"], dtype=bool)
    hidden = shift.copy()
    if settle_s > 0:
        for i in np.flatnonzero(shift[:-1] & ~shift[1:]) + 1:  # first step after each shift
            hidden[i:] |= (t[i:] - t[i]) < settle_s
    a = np.where(hidden, np.nan, s["a_mps2"]).astype(np.float64)
    return AccelerationCurve(label, np.asarray(s["v_mps"], dtype=np.float64), a)


def curve_from_samples(v_mps: ArrayLike, a_mps2: ArrayLike, gear: ArrayLike, label: str) -> AccelerationCurve:
    """a(v) from database samples of one run (ordered by speed); a NaN is inserted between
    samples of different gears, so the line never bridges a shift."""
    v = np.asarray(v_mps, dtype=np.float64)
    a = np.asarray(a_mps2, dtype=np.float64)
    g = np.asarray(gear)
    if v.size == 0:
        return AccelerationCurve(f"{label} (no samples)", v, a, markers=True)
    cut = np.flatnonzero(np.diff(g) != 0) + 1
    return AccelerationCurve(label, np.insert(v, cut, np.nan), np.insert(a, cut, np.nan), markers=True)


def save_figure(fig: Figure, out: Path, dpi: int = 120) -> Path:
    """Write ``fig`` as PNG to ``out`` (parent directories created), close it and return ``out``."""
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi, metadata={"Software": "maxaccel plot (matplotlib)"})
    plt.close(fig)
    return out


def plot_max_driving_force(ax: plt.Axes, vehicle: Vehicle, slope_deg: float = 0.0, load_kg: float = 0.0,
                           resistance_slopes_deg: Sequence[float] = (0.0, 5.0, 10.0)) -> None:
    """Maximal driving force on the wheels, max over gears of the traction characteristic (paper
    Fig. 2b), shaded by the gear that delivers it, with the driving resistance at a few slopes [°]."""
    tc = traction_characteristic(vehicle, slope_deg, load_kg)
    v_kmh = tc.v_mps * 3.6
    per_gear = np.where(np.isnan(tc.force_per_gear_n), -np.inf, tc.force_per_gear_n)
    best = np.argmax(per_gear, axis=0)
    env_kn = tc.envelope_n / 1000.0
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for g in range(tc.force_per_gear_n.shape[0]):
        sel = (best == g) & np.isfinite(env_kn)
        if not sel.any():
            continue
        idx = np.flatnonzero(sel)
        span = slice(idx[0], min(idx[-1] + 2, v_kmh.size))  # close the gap to the next gear
        ax.fill_between(v_kmh[span], 0.0, env_kn[span], color=colors[g % len(colors)], alpha=0.35,
                        lw=0, label=f"gear {g + 1}")
    ax.plot(v_kmh, env_kn, "k-", lw=1.8, label="max. driving force")
    shifts = np.flatnonzero(np.diff(best) > 0)
    for i in shifts:
        ax.axvline(v_kmh[i + 1], color="0.4", lw=0.6, ls="--")
    for k, slope in enumerate(resistance_slopes_deg):
        res = driving_resistance_kn(vehicle, tc.v_mps, slope, load_kg)
        ax.plot(v_kmh, res, color="r", lw=1.2, ls=_LINESTYLES[(k + 1) % len(_LINESTYLES)],
                label=f"resistance, α = {slope:g}°")
    ax.set_xlabel("v [km/h]")
    ax.set_ylabel("max. F_n [kN]")
    ax.set_ylim(0.0, 1.08 * float(np.nanmax(env_kn)))
    ax.set_xlim(0.0, float(v_kmh[np.isfinite(env_kn)][-1]) * 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)


def driving_resistance_kn(vehicle: Vehicle, v_mps: NDArray[np.float64], slope_deg: float,
                          load_kg: float) -> NDArray[np.float64]:
    """Driving resistance [kN] at steady speed ``v_mps`` [m/s], slope [°] and additional load [kg]."""
    from dynamics.physics.powertrain import driving_resistance_n

    return np.asarray(driving_resistance_n(vehicle, v_mps, slope_deg, load_kg), dtype=np.float64) / 1000.0


def figure_traction(vehicle: Vehicle, title: str, slope_deg: float = 0.0, load_kg: float = 0.0) -> Figure:
    """Paper Fig. 2: (a) traction characteristic per gear with envelope and resistance, (b) the
    maximal driving force on the wheels. Two axes."""
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(11, 4.3))
    plot_traction(ax_a, vehicle, slope_deg, load_kg)
    ax_a.set_title(f"a) traction characteristic F_n(v) per gear (α = {slope_deg:g}°)", fontsize=10)
    plot_max_driving_force(ax_b, vehicle, slope_deg, load_kg)
    ax_b.set_title("b) maximal driving force on the wheels (envelope)", fontsize=10)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return fig


def plot_acceleration_curves(ax: plt.Axes, curves: Sequence[AccelerationCurve], title: str) -> None:
    """Several a(v) curves in one axes: v [m/s] on x, a [m/s²] on y."""
    for k, c in enumerate(curves):
        ax.plot(c.v_mps, c.a_mps2, lw=max(2.2 - 0.25 * k, 1.0), ls=_LINESTYLES[k % len(_LINESTYLES)],
                marker="." if c.markers else None, ms=3, label=c.label)
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xlabel("v [m/s]")
    ax.set_ylabel("a [m/s²]")
    ax.set_xlim(left=0.0)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)


def figure_acceleration_panels(panels: Sequence[tuple[str, Sequence[AccelerationCurve]]], title: str) -> Figure:
    """Paper Figs. 3-5: one a(v) panel per vehicle, side by side, sharing the y axis."""
    fig, axes = plt.subplots(1, len(panels), figsize=(5.5 * len(panels), 4.3), squeeze=False, sharey=True)
    for ax, (panel_title, curves) in zip(axes[0], panels, strict=True):
        plot_acceleration_curves(ax, curves, panel_title)
    for ax in axes[0, 1:]:
        ax.set_ylabel("")
        ax.tick_params(labelleft=True)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return fig


@dataclass(frozen=True)
class SurfacePanel:
    """One fitted-surface panel: a(v, y) of ``limits`` over its fitted domain, y = ``axis``
    (``"slope_deg"`` or ``"load_kg"``), the other variable held at ``slope_deg`` [°] / ``load_kg``
    [kg]. ``samples`` optionally holds (v [m/s], y, a [m/s²]) arrays of database samples to overlay."""

    title: str
    limits: AccelerationLimits
    axis: str
    slope_deg: float = 0.0
    load_kg: float = 0.0
    samples: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]] | None = None


_AXIS_LABELS = {"slope_deg": "α [°]", "load_kg": "m_d [kg]"}


def limit_grid(panel: SurfacePanel, n_v: int = 80, n_y: int = 50) -> tuple[
    NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]
]:
    """Meshgrid (V [m/s], Y [° or kg], A [m/s²]) of the fitted a_max over the fitted domain."""
    if panel.axis not in _AXIS_LABELS:
        raise ValueError(f"axis must be one of {sorted(_AXIS_LABELS)}, got {panel.axis!r}")
    v_lo, v_hi = panel.limits.domain("v_mps")
    y_lo, y_hi = panel.limits.domain(panel.axis)
    if not np.isfinite(y_lo):  # the file has no such axis: show the held value only
        y_lo = y_hi = panel.slope_deg if panel.axis == "slope_deg" else panel.load_kg
    v, y = np.meshgrid(np.linspace(v_lo, v_hi, n_v), np.linspace(y_lo, y_hi, n_y))
    if panel.axis == "slope_deg":
        a = panel.limits.a_max(v, y, panel.load_kg)
    else:
        a = panel.limits.a_max(v, panel.slope_deg, y)
    return v, y, np.asarray(a, dtype=np.float64)


def _domain_text(limits: AccelerationLimits, axis: str) -> str:
    v_lo, v_hi = limits.domain("v_mps")
    y_lo, y_hi = limits.domain(axis)
    unit = "°" if axis == "slope_deg" else " kg"
    deg = "-".join(str(d) for d in limits.degrees)
    model = f"Eq. 3 ({deg})" if limits.spline is None else "gear_spline"
    return f"{model} fit on v {v_lo:g}…{v_hi:g} m/s, {_AXIS_LABELS[axis].split()[0]} {y_lo:g}…{y_hi:g}{unit}"


def figure_limit_surfaces(panels: Sequence[SurfacePanel], title: str, style: str = "contour") -> Figure:
    """Paper Figs. 6-8: fitted a_max over (v, α) or (v, m_d), one panel per vehicle, on its fitted
    domain. ``style`` is ``"surface"`` (3-D surface, as in the paper; one axes per panel) or
    ``"contour"`` (filled contours with the a = 0 line and the panel's database samples, if any; one
    axes per panel plus one colorbar). mplot3d cannot hide points behind a surface, so the 3-D style
    draws no samples."""
    if style not in ("surface", "contour"):
        raise ValueError(f"style must be 'surface' or 'contour', got {style!r}")
    grids = [limit_grid(p) for p in panels]
    a_lo = min(float(np.nanmin(g[2])) for g in grids)
    a_hi = max(float(np.nanmax(g[2])) for g in grids)
    norm = matplotlib.colors.Normalize(vmin=a_lo, vmax=a_hi)
    cmap = matplotlib.colormaps["viridis"]
    fig = plt.figure(figsize=(5.8 * len(panels), 5.0 if style == "surface" else 4.4))
    mappable = None
    for k, (panel, (v, y, a)) in enumerate(zip(panels, grids, strict=True)):
        ylabel = _AXIS_LABELS[panel.axis]
        held = f"m_d = {panel.load_kg:g} kg" if panel.axis == "slope_deg" else f"α = {panel.slope_deg:g}°"
        subtitle = f"{panel.title}\n{held}; {_domain_text(panel.limits, panel.axis)}"
        if style == "surface":
            ax3 = fig.add_subplot(1, len(panels), k + 1, projection="3d")
            ax3.plot_surface(v, y, a, cmap=cmap, norm=norm, rstride=2, cstride=2, lw=0.2, edgecolor="0.3",
                             alpha=0.95, antialiased=True)
            ax3.contour(v, y, a, levels=[0.0], colors="r", linewidths=1.5)
            ax3.set_xlabel("v [m/s]")
            ax3.set_ylabel(ylabel)
            ax3.set_zlabel("a [m/s²]")
            ax3.set_zlim(a_lo, a_hi)
            ax3.view_init(elev=25, azim=-60)
            ax3.set_title(subtitle, fontsize=9)
        else:
            ax = fig.add_subplot(1, len(panels), k + 1)
            mappable = ax.contourf(v, y, a, levels=16, cmap=cmap, norm=norm)
            ax.contour(v, y, a, levels=[0.0], colors="r", linewidths=1.5)
            handles: list[Any] = [Line2D([], [], color="r", lw=1.5, label="a = 0 (fitted)")]
            if panel.samples is not None:
                sv, sy, _ = panel.samples
                handles.append(ax.scatter(sv, sy, s=2, c="k", alpha=0.5, label="simulated samples (database)"))
            ax.legend(handles=handles, fontsize=7, loc="upper right")
            ax.set_xlabel("v [m/s]")
            ax.set_ylabel(ylabel)
            ax.set_title(subtitle, fontsize=9)
    if style == "contour" and mappable is not None:
        fig.tight_layout(rect=(0, 0, 0.93, 0.93))
        cax = fig.add_axes((0.94, 0.12, 0.012, 0.7))
        fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap), cax=cax, label="a [m/s²]")
    else:
        fig.subplots_adjust(left=0.02, right=0.96, top=0.84, bottom=0.04, wspace=0.08)
    fig.suptitle(title, fontsize=11)
    return fig
