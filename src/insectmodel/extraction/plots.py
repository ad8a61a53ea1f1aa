"""Diagnostic plots of the extraction: each step's traces with the points it picked marked."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from insectmodel.extraction.animal import Extraction  # noqa: E402
from insectmodel.plotting import save_figure  # noqa: E402


def save(fig, path: Path | str) -> Path:
    return save_figure(fig, path, dpi=72)  # PNG + SVG twin


def _grid(n: int, w: float = 3.2, h: float = 2.4):
    cols = min(4, max(n, 1))
    rows = max(1, math.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(w * cols, h * rows), squeeze=False)
    for ax in axes.flat[n:]:
        ax.axis("off")
    return fig, list(axes.flat)


def _decimate(t, *ys, n=4000):
    step = max(1, len(t) // n)
    return (t[::step], *[y[::step] for y in ys])


def plot_passive(ex: Extraction, path):
    marks = ex.marks.get("passive", [])
    fig, axes = plt.subplots(2, 1, figsize=(10, 5), sharex=True, squeeze=False)
    ax_l, ax_f = axes[0][0], axes[1][0]
    for m in marks:
        tr = m["trace"]
        t, L, F = _decimate(tr.time_s, tr.length_mm, tr.force_mN)
        ax_l.plot(t, L, lw=0.8)
        ax_f.plot(t, F, lw=0.6, color="0.3")
        if m["slack_s"] is not None:
            ax_f.axvline(m["slack_s"], color="tab:orange", lw=0.8, ls=":", label="slack stimulation")
        for r in m["reads"]:
            if "t_read_s" not in r:
                continue
            c = "tab:red" if r["used"] else "tab:gray"
            ax_f.axvspan(r["t_read_s"] - 1.0, r["t_read_s"], color=c, alpha=0.3)
            if r["used"]:
                ax_f.plot(r["t_read_s"], r["force_mN"], "*", color=c, ms=10)
            ax_l.axvline(r["hold_start_s"], color="0.6", lw=0.5)
    ax_l.set_ylabel("length (mm, rel. rest)")
    ax_f.set_ylabel("force (mN)")
    ax_f.set_xlabel("time (s)")
    ax_l.set_title(f"{ex.animal}: passive stretch - steady-state read-outs (*) at the protocol times")
    return save(fig, path)


def plot_isometric(ex: Extraction, path, step: str = "isometric"):
    """All trials of the step overlaid, aligned on the stimulation onset; one panel per frequency for
    force-length, one panel for the twitch and the trains at rest length."""
    marks = ex.marks.get(step, [])
    groups: dict[str, list[dict]] = {}
    for m in marks:
        f = m["frequency_hz"]
        key = "rest length" if step == "isometric" else f"{f:g} Hz"
        groups.setdefault(key, []).append(m)
    fig, axes = _grid(len(groups), w=4.5, h=3.0)
    for ax, (key, ms) in zip(axes, groups.items()):
        for m in ms:
            tr, pk = m["trace"], m["peak"]
            w = tr.window(m["onset"] - 0.15, pk["t_peak_s"] + 0.4)
            t, F = _decimate(w.time_s - m["onset"], w.force_mN, n=1500)
            f = m["frequency_hz"]
            lab = (f"{m['offset']:+.2f} mm" if "offset" in m else ("twitch" if not np.isfinite(f) else f"{f:g} Hz"))
            (line,) = ax.plot(t, F, lw=0.7, label=lab)
            ax.plot(pk["t_peak_s"] - m["onset"], pk["peak_mN"], "*", color=line.get_color(), ms=9)
            ax.hlines(pk["baseline_mN"], -0.15, 0, color=line.get_color(), lw=1.5)
        ax.set_title(key, fontsize=8)
        ax.set_xlabel("time after stimulation onset (s)", fontsize=7)
        ax.set_ylabel("force (mN)", fontsize=7)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=6)
    fig.suptitle(f"{ex.animal}: {step.replace('_', '-')} - peak (*) minus passive force before stimulation (bar)",
                 fontsize=9)
    fig.subplots_adjust(left=0.1, right=0.98, bottom=0.15, top=0.85, wspace=0.3, hspace=0.45)
    return save(fig, path)


def plot_quick_release(ex: Extraction, path):
    """Releases overlaid per frequency (time after the release, ms): L1, the slow-phase line and window, L2."""
    marks = ex.marks.get("quick_release", [])
    groups: dict[str, list[dict]] = {}
    for m in marks:
        key = f"{m['frequency_hz']:g} Hz, " + ("lengthening" if m["rel"] > 1 else "shortening")
        groups.setdefault(key, []).append(m)
    fig, axes = _grid(len(groups), w=4.2, h=3.0)
    for ax, (key, ms) in zip(axes, groups.items()):
        for m in ms:
            tr, r = m["trace"], m["res"]
            w = tr.window(r["release_s"] - 0.005, r["t_slow_s"] + 0.035)
            (line,) = ax.plot((w.time_s - r["release_s"]) * 1e3, w.length_mm - r["L1_rel_mm"], lw=0.6,
                              label=f"x{m['rel']:g}" + ("" if m["used"] else " excluded"))
            tt = np.array([r["t_step_s"], r["t_slow_s"] + 0.025])
            fit = r["line_a"] + r["slope_mm_s"] * (tt - r["line_t0"]) - r["L1_rel_mm"]
            ax.plot((tt - r["release_s"]) * 1e3, fit, color="k", lw=0.8, ls="--" if m["used"] else ":")
            ax.plot((r["t_step_s"] - r["release_s"]) * 1e3, r["L2_rel_mm"] - r["L1_rel_mm"], "o",
                    color=line.get_color(), ms=4)
            ax.plot([(r["t_slow_s"] - r["release_s"]) * 1e3], [fit[0] + r["slope_mm_s"] * (r["t_slow_s"] - r["t_step_s"])],
                    "|", color="k", ms=10)
        ax.axhline(0, color="0.6", lw=0.6)
        ax.set_title(key, fontsize=8)
        ax.set_xlabel("time after the release (ms)", fontsize=7)
        ax.set_ylabel("length - L1 (mm)", fontsize=7)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=6)
    fig.suptitle(f"{ex.animal}: quick releases - slow-phase line (dashed; | = slow-phase start), L2 (o)", fontsize=9)
    fig.subplots_adjust(left=0.1, right=0.98, bottom=0.15, top=0.85, wspace=0.3, hspace=0.45)
    return save(fig, path)


def plot_fatigue(ex: Extraction, path):
    f = ex.fatigue
    fig, ax = plt.subplots(figsize=(7, 3.2))
    for freq, g in f.groupby(f["frequency_hz"].fillna(-1)):
        ax.plot(g["order"], g["fraction_of_max"], "o-", label="twitch" if freq < 0 else f"{freq:g} Hz")
    bad = f[~f["ok"].astype(bool)]
    ax.plot(bad["order"], bad["fraction_of_max"], "x", color="red", ms=10, label="below criterion")
    ax.axhline(0.8, color="red", lw=0.8, ls="--")
    ax.set_xlabel("session order")
    ax.set_ylabel("force / max of its frequency")
    ax.legend(fontsize=7, ncol=3)
    ax.set_title(f"{ex.animal}: fatigue criterion (repeated isometric forces >= 80 % of their maximum)", fontsize=9)
    fig.subplots_adjust(left=0.06, right=0.98, bottom=0.08, top=0.9, wspace=0.3, hspace=0.45)
    return save(fig, path)


def plot_all(ex: Extraction, folder: Path | str) -> list[Path]:
    folder = Path(folder)
    return [plot_passive(ex, folder / "passive.png"),
            plot_isometric(ex, folder / "force_activation.png", "isometric"),
            plot_isometric(ex, folder / "force_length.png", "force_length"),
            plot_quick_release(ex, folder / "quick_release.png"),
            plot_fatigue(ex, folder / "fatigue.png")]
