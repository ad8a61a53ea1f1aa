"""The thesis's schematic figures, drawn with matplotlib (Figs 2.1, 3.2, 3.3, 3.5, 3.13, 5.1, 5.2).

Figs 3.2 and 3.13 are printed as schematic time courses; the virtual lab also plots them from recorded
traces (``fig_3_2.png``), so the schematic versions are the variants ``fig_3_2_schematic.png`` and
``fig_3_13_schematic.png``. The keys of :data:`SCHEMATICS` are the file stems.

These figures explain concepts, not data: the curves in them are idealised shapes (arbitrary units), drawn
from the relations the thesis states (quadratic series spring, eq 3.2; first-order activation filter,
eq 5.3), never from thesis numbers.  Fig 5.1's configuration matrix follows the text of section 5.2.1.4
(the transcribed tables repeat one pattern, see docs/errata.md).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np

DARK = "0.25"
LIGHT = "0.85"


# matplotlib is imported when a schematic is drawn, not with the module: the workflow reads SCHEMATICS' keys
# each time Snakemake parses it (every run, dry run and cluster job), and pyplot costs a third of a CPU-second
# there (issue 16).
def _pyplot():
    from insectmodel.plotting import plt  # selects the Agg backend

    return plt


def _patches():
    from matplotlib import patches

    return patches


def _save(fig, path: Path | str) -> Path:
    from insectmodel.plotting import PRINT_DPI, save_figure

    return save_figure(fig, path, dpi=PRINT_DPI)  # print resolution (issue 13; was 110 dpi); PNG + SVG twin


def _arrow(ax, p0, p1, *, dashed=False, color="k", lw=1.3, style="-|>", rad=0.0):
    ax.add_patch(_patches().FancyArrowPatch(p0, p1, arrowstyle=style, mutation_scale=12, lw=lw, color=color,
                                            linestyle="--" if dashed else "-", connectionstyle=f"arc3,rad={rad}",
                                            shrinkA=0, shrinkB=0))


def _box(ax, xy, w, h, text, *, fc="white", ec="k", fontsize=9, color="k", round_=True):
    style = "round,pad=0.02,rounding_size=0.03" if round_ else "square,pad=0.0"
    ax.add_patch(_patches().FancyBboxPatch(xy, w, h, boxstyle=style, fc=fc, ec=ec, lw=1.2))
    ax.text(xy[0] + w / 2, xy[1] + h / 2, text, ha="center", va="center", fontsize=fontsize, color=color)


def _blank(ax, xlim=(0, 1), ylim=(0, 1)):
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("auto")
    ax.axis("off")


def _spring(x0, x1, y, n=6, amp=0.03):
    """Zig-zag polyline of a spring from (x0, y) to (x1, y)."""
    xs = np.linspace(x0, x1, 2 * n + 3)
    ys = np.full_like(xs, y)
    ys[2:-2:2] += amp
    ys[3:-2:2] -= amp
    return xs, ys


# ---------------------------------------------------------------------------------------------- 2.1
def fig_2_1(path: Path | str) -> Path:
    """Key concepts of leg control: one CPG per joint (a); CPG, motor systems and sense organs (b)."""
    fig, (a, b) = _pyplot().subplots(1, 2, figsize=(10, 4.2))
    _blank(a)
    joints = [("TC", "Pro", "Ret"), ("CT", "Lev", "Dep"), ("FT", "Ext", "Flex")]
    ys = [0.8, 0.5, 0.2]
    for (joint, s1, s2), y in zip(joints, ys):
        a.add_patch(_patches().Ellipse((0.35, y), 0.42, 0.2, fc="white", ec="k", lw=1.3))
        a.text(0.08, y, joint, ha="center", va="center", fontsize=11, weight="bold")
        for dx, s in ((-0.09, s1), (0.09, s2)):
            a.add_patch(_patches().Circle((0.35 + dx, y), 0.055, fc=LIGHT, ec="k"))
            a.text(0.35 + dx, y, s, ha="center", va="center", fontsize=8)
        _arrow(a, (0.30, y + 0.02), (0.40, y + 0.02), style="<|-|>", lw=0.8)
        for dy in (0.045, -0.045):
            a.add_patch(_patches().Rectangle((0.78, y + dy - 0.03), 0.08, 0.06, fc=DARK, ec="k"))
            _arrow(a, (0.35 + (0.09 if dy < 0 else -0.09), y + (0.055 if dy > 0 else -0.055)),
                   (0.78, y + dy), lw=0.8)
    for y0, y1 in ((ys[0], ys[1]), (ys[1], ys[2])):
        _arrow(a, (0.62, y0 - 0.07), (0.62, y1 + 0.07), dashed=True, style="<|-|>", lw=0.9)
    a.text(0.82, 0.98, "motor systems", ha="center", fontsize=8)
    a.text(0.0, 1.0, "a", fontsize=13, weight="bold", va="top")
    a.text(0.66, 0.65, "weak\ncoupling", fontsize=7, ha="left", va="center", color="0.3")

    _blank(b)
    b.add_patch(_patches().Ellipse((0.3, 0.55), 0.36, 0.22, fc="white", ec="k", lw=1.3))
    b.text(0.3, 0.7, "CPG", ha="center", fontsize=10, weight="bold")
    for dx, s in ((-0.08, "A"), (0.08, "B")):
        b.add_patch(_patches().Circle((0.3 + dx, 0.55), 0.05, fc=LIGHT, ec="k"))
        b.text(0.3 + dx, 0.55, s, ha="center", va="center", fontsize=9)
    _box(b, (0.62, 0.72), 0.22, 0.1, "motor system A", fc=DARK, color="white", fontsize=8)
    _box(b, (0.62, 0.33), 0.22, 0.1, "motor system B", fc=DARK, color="white", fontsize=8)
    _arrow(b, (0.27, 0.6), (0.62, 0.77))
    _arrow(b, (0.35, 0.5), (0.62, 0.38))
    _box(b, (0.62, 0.06), 0.22, 0.1, "movement", fontsize=8)
    _arrow(b, (0.73, 0.33), (0.73, 0.16))
    _arrow(b, (0.92, 0.77), (0.92, 0.16), style="-")
    _arrow(b, (0.84, 0.77), (0.92, 0.77), style="-")
    _arrow(b, (0.92, 0.11), (0.84, 0.11))
    _box(b, (0.13, 0.06), 0.18, 0.1, "SO", fontsize=9)
    _arrow(b, (0.62, 0.11), (0.31, 0.11))
    _arrow(b, (0.22, 0.16), (0.25, 0.45), color="0.2")
    b.text(0.05, 0.3, "timing", fontsize=8, color="0.2")
    _arrow(b, (0.31, 0.14), (0.62, 0.36), color="0.45", dashed=True)
    b.text(0.38, 0.2, "magnitude", fontsize=8, color="0.45")
    b.text(0.0, 1.0, "b", fontsize=13, weight="bold", va="top")
    fig.suptitle("Fig 2.1  Key concepts of stick insect leg control (schematic)", fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


# ---------------------------------------------------------------------------------------- 3.2 / 3.13
def _quick_release_shape(t):
    """Idealised quick release (arbitrary units): isometric rise, release at t=0.6, SE step with a brief
    damped oscillation, then slower active shortening."""
    t_on, t_rel, t_off = 0.1, 0.6, 1.1
    force = np.where(t < t_on, 0.0, 1.0 - np.exp(-(t - t_on) / 0.08))
    force = np.where(t >= t_rel, 0.55, force)
    force = np.where(t >= t_off, 0.55 * np.exp(-(t - t_off) / 0.06), force)
    dt = np.clip(t - t_rel, 0, None)
    se_step = 0.3 * (1 - np.exp(-dt / 0.002) * np.cos(2 * np.pi * dt / 0.012))
    slow = 0.5 * (1 - np.exp(-dt / 0.25))
    length = np.where(t < t_rel, 0.0, -(se_step + slow))
    after = np.clip(t - t_off, 0, None)
    length = np.where(t >= t_off, length[np.searchsorted(t, t_off)] * np.exp(-after / 0.15), length)
    stim = ((t >= t_on) & (t < t_off) & (np.mod(t - t_on, 0.0125) < 0.0015)).astype(float)
    return force, length, stim, t_rel


def _quick_release_figure(path, title, inset_text, velocity_inset: bool) -> Path:
    t = np.linspace(0, 1.5, 6001)
    force, length, stim, t_rel = _quick_release_shape(t)
    fig, axes = _pyplot().subplots(3, 1, figsize=(7, 5.2), sharex=True, gridspec_kw={"height_ratios": [0.5, 1.3, 1.3]})
    axes[0].plot(t, stim, color="0.3", lw=0.6)
    axes[0].set_ylabel("stim.")
    axes[1].plot(t, force, "k")
    axes[1].annotate("F$_1$", (t_rel, 0.99), (t_rel - 0.15, 1.05), arrowprops={"arrowstyle": "->"})
    axes[1].annotate("F$_2$ (counter force)", (t_rel + 0.05, 0.55), (t_rel + 0.15, 0.8),
                     arrowprops={"arrowstyle": "->"})
    axes[1].axvline(t_rel, color="0.6", ls=":")
    axes[1].set_ylabel("force (a.u.)")
    axes[1].text(0.25, 0.2, "position control\n(isometric)", fontsize=8)  # right of the rising force
    axes[1].text(t_rel + 0.02, 0.2, "force control", fontsize=8)
    axes[2].plot(t, length, "k")
    axes[2].axvline(t_rel, color="0.6", ls=":")
    axes[2].set_ylabel("length (a.u.)")
    axes[2].set_xlabel("time (a.u.)")
    ins = axes[2].inset_axes([0.06, 0.1, 0.36, 0.55])
    m = (t > t_rel - 0.01) & (t < t_rel + 0.06)
    ins.plot(t[m], length[m], "k")
    ins.set_xticks([])
    ins.set_yticks([])
    i_l2 = np.searchsorted(t, t_rel + 0.012)
    ins.axhline(0.0, color="0.5", ls="--", lw=0.8)
    ins.axhline(length[i_l2], color="0.5", ls="--", lw=0.8)
    ins.text(t_rel - 0.009, -0.01, "L$_1$", fontsize=8, va="top")
    ins.text(t_rel - 0.009, length[i_l2] + 0.01, "L$_2$", fontsize=8, va="bottom")
    if velocity_inset:
        j0 = i_l2
        j1 = np.searchsorted(t, t_rel + 0.032)
        slope = (length[j1] - length[j0]) / (t[j1] - t[j0])
        tt = t[j0:j1 + 1]
        ins.plot(tt, length[j0] + slope * (tt - t[j0]), color="tab:red", lw=2)
        # between the L1 and L2 lines, right of the recoil: inside the inset, clear of the traces
        ins.text(0.95, 0.6, "slope over 20 ms\n= CE velocity", fontsize=7, color="tab:red", va="center",
                 ha="right", transform=ins.transAxes)
    ins.set_title(inset_text, fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def fig_3_2(path: Path | str) -> Path:
    return _quick_release_figure(
        path, "Fig 3.2  Quick release for series elasticity (schematic)",
        "rapid SE step L$_1$→L$_2$,\noscillation, slow shortening", velocity_inset=False)  # 2 lines: clear of t_rel


def fig_3_13(path: Path | str) -> Path:
    return _quick_release_figure(
        path, "Fig 3.13  Quick release for the force-velocity curve (schematic)",
        "contraction velocity\nafter the discontinuity", velocity_inset=True)


# ---------------------------------------------------------------------------------------------- 3.3
def fig_3_3(path: Path | str) -> Path:
    """CE and PE side by side, in series with the series elastic spring SE."""
    fig, ax = _pyplot().subplots(figsize=(7, 3))
    _blank(ax)
    y_top, y_bot, y_mid = 0.72, 0.32, 0.52
    ax.plot([0.05, 0.12], [y_mid, y_mid], "k", lw=1.5)
    ax.plot([0.12, 0.12], [y_bot, y_top], "k", lw=1.5)
    ax.plot([0.12, 0.25], [y_top, y_top], "k", lw=1.5)
    _box(ax, (0.25, y_top - 0.08), 0.2, 0.16, "CE", fc=LIGHT, fontsize=11, round_=False)
    ax.plot([0.45, 0.58], [y_top, y_top], "k", lw=1.5)
    xs, ys = _spring(0.12, 0.58, y_bot, n=7, amp=0.05)
    ax.plot(xs, ys, "k", lw=1.5)
    ax.text(0.35, y_bot - 0.13, "PE", ha="center", fontsize=11)
    ax.plot([0.58, 0.58], [y_bot, y_top], "k", lw=1.5)
    xs, ys = _spring(0.58, 0.9, y_mid, n=6, amp=0.05)
    ax.plot(xs, ys, "k", lw=1.5)
    ax.text(0.74, y_mid + 0.1, "SE", ha="center", fontsize=11)
    ax.plot([0.9, 0.97], [y_mid, y_mid], "k", lw=1.5)
    ax.text(0.03, y_mid, "origin", ha="right", va="center", fontsize=8)
    ax.text(0.98, y_mid, "tendon", ha="left", va="center", fontsize=8)
    ax.text(0.35, 0.95, "contractile element (CE) ∥ parallel elasticity (PE), in series with SE",
            ha="center", fontsize=8)
    fig.suptitle("Fig 3.3  Arrangement of the Hill-type model components", fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


# ---------------------------------------------------------------------------------------------- 3.5
def fig_3_5(path: Path | str) -> Path:
    """Quadratic series spring F = k L_SE^2 (eq 3.2): measured F1, F2, dL; unknown L1SE, L2SE."""
    k = 1.0  # arbitrary units: the scheme shows the shape, not a fitted value
    l_se = np.linspace(0, 1.1, 200)
    f1, f2 = 1.0, 0.36
    l1, l2 = np.sqrt(f1 / k), np.sqrt(f2 / k)  # eq 3.3: L_SE = m sqrt(F), m = 1/sqrt(k)
    fig, ax = _pyplot().subplots(figsize=(6, 4.2))
    ax.plot(l_se, k * l_se ** 2, "k", lw=1.6, label="F = k$_3$·L$_{SE}^2$ (eq 3.2)")
    for f, ll, name in ((f1, l1, "1"), (f2, l2, "2")):
        ax.plot([0, ll], [f, f], color="0.5", ls="--", lw=0.9)
        ax.plot([ll, ll], [0, f], color="0.5", ls="--", lw=0.9)
        ax.text(-0.02, f, f"F$_{name}$", ha="right", va="center")
        ax.text(ll, -0.06, f"L$_{{{name}SE}}$", ha="center", va="top")
        ax.plot(ll, f, "ko")
    ax.annotate("", (l2, 0.15), (l1, 0.15), arrowprops={"arrowstyle": "<|-|>"})
    ax.text((l1 + l2) / 2, 0.18, "ΔL$_{SE}$ = L$_2$ − L$_1$ (measured)", ha="center", fontsize=8)
    ax.text(0.05, 0.85, "measured: F$_1$, F$_2$, ΔL\nunknown: L$_{1SE}$, L$_{2SE}$\n"
            "m = ΔL$_{SE}$ / (√F$_1$ − √F$_2$) (eq 3.7), k$_3$ = 1/m² (eq 3.4)",
            transform=ax.transAxes, va="top", fontsize=8)
    ax.set_xlim(-0.02, 1.15)
    ax.set_ylim(0, 1.3)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_xlabel("series elastic length L$_{SE}$")
    ax.set_ylabel("force")
    ax.legend(loc="lower right", fontsize=8, frameon=False)
    fig.suptitle("Fig 3.5  Analytic derivation of k$_3$ from quick releases (schematic)", fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


# ---------------------------------------------------------------------------------------------- 5.1
COMPONENTS = ("MM", "DP", "AD", "Hill", "Fmax")
SETTINGS = ("muscle specific", "averaged", "constant")
# Section 5.2.1.4: muscle mass and damping are constant in all configurations; the configurations
# differ in which of activation dynamics, Hill model and Fmax are muscle specific or averaged.
CONFIGURATIONS = {
    "muscle specific": {"MM": "constant", "DP": "constant", "AD": "muscle specific",
                        "Hill": "muscle specific", "Fmax": "muscle specific"},
    "all averaged": {"MM": "constant", "DP": "constant", "AD": "averaged", "Hill": "averaged", "Fmax": "averaged"},
    "Fmax specific": {"MM": "constant", "DP": "constant", "AD": "averaged", "Hill": "averaged",
                      "Fmax": "muscle specific"},
    "Fmax averaged": {"MM": "constant", "DP": "constant", "AD": "muscle specific", "Hill": "muscle specific",
                      "Fmax": "averaged"},
}


def fig_5_1(path: Path | str) -> Path:
    fig, axes = _pyplot().subplots(2, 2, figsize=(9, 4.6))
    for ax, (name, cfg) in zip(axes.flat, CONFIGURATIONS.items()):
        _blank(ax, (0, len(COMPONENTS) + 2.6), (0, len(SETTINGS) + 1.2))
        for j, comp in enumerate(COMPONENTS):
            ax.text(j + 0.5, len(SETTINGS) + 0.3, comp.replace("Fmax", "F$_{max}$"), ha="center", fontsize=9)
            for i, setting in enumerate(SETTINGS):
                y = len(SETTINGS) - 1 - i
                ax.add_patch(_patches().Rectangle((j + 0.1, y + 0.1), 0.8, 0.8,
                                                  fc=DARK if cfg[comp] == setting else "white", ec="0.5"))
        for i, setting in enumerate(SETTINGS):
            ax.text(len(COMPONENTS) + 0.15, len(SETTINGS) - 1 - i + 0.5, f"{setting} settings", va="center",
                    fontsize=8)
        ax.set_title(f"{name} configuration", fontsize=9)
    fig.text(0.5, 0.01, "MM: muscle mass   DP: passive damping   AD: activation dynamics   Hill: Hill model   "
             "F$_{max}$: maximum muscle force", ha="center", fontsize=8)
    fig.suptitle("Fig 5.1  The four muscle model configurations", fontsize=10)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    return _save(fig, path)


# ---------------------------------------------------------------------------------------------- 5.2
def activation_filter(x: np.ndarray, filter_: float, scaling: float) -> np.ndarray:
    """Recursive first-order low-pass of the activation dynamics (eq 5.1/5.2 with input scaling)."""
    act = np.zeros_like(x, dtype=float)
    prev = 0.0
    for n, xn in enumerate(x):
        prev = (1 - filter_) * scaling * xn + filter_ * prev  # eq 5.1 with a = 1 - filter, b = filter
        act[n] = prev
    return act


def fig_5_2(path: Path | str) -> Path:
    dt = 0.001  # 1 ms unit pulses
    t = np.arange(0, 0.6, dt)
    spikes = np.zeros_like(t)
    burst_times = np.concatenate([0.05 + np.cumsum(np.full(12, 0.011)), 0.3 + np.cumsum(np.full(8, 0.016))])
    spikes[np.searchsorted(t, burst_times)] = 1.0
    fig = _pyplot().figure(figsize=(9, 6))
    ax_in = fig.add_axes([0.08, 0.74, 0.84, 0.13])
    ax_in.vlines(t[spikes > 0], 0, 1, color="k", lw=0.8)
    ax_in.set_xlim(0, 0.6)
    ax_in.set_yticks([])
    ax_in.set_title("pulse pattern (unit amplitude, 1 ms)", fontsize=9)
    ax_ad = fig.add_axes([0.08, 0.45, 0.38, 0.22])
    imp = np.zeros(200)
    imp[10] = 1.0
    for (flt, sc, style) in ((0.97, 6.0, "-"), (0.9, 3.0, "--")):
        ax_ad.plot(np.arange(200) * dt, activation_filter(imp, flt, sc), "k", ls=style,
                   label=f"filter {flt}, scaling {sc}")
    ax_ad.vlines([10 * dt], 0, 0.1, color="0.4")
    ax_ad.set_title("activation dynamics: impulse responses (eqs 5.1-5.2)", fontsize=9)
    ax_ad.set_xlabel("time (s)", fontsize=8)
    ax_ad.legend(fontsize=7, frameon=False)
    ax_ad.tick_params(labelsize=7)
    ax_act = fig.add_axes([0.56, 0.45, 0.38, 0.22])
    ax_act.plot(t, activation_filter(spikes, 0.97, 6.0), "k")
    ax_act.set_title("activation for the pulse pattern above", fontsize=9)
    ax_act.set_xlabel("time (s)", fontsize=8)
    ax_act.tick_params(labelsize=7)
    ax = fig.add_axes([0.0, 0.0, 1.0, 0.4])
    _blank(ax)
    _box(ax, (0.03, 0.45), 0.22, 0.35, "activation dynamics\n(filter, scaling)", fc=LIGHT, fontsize=9)
    _box(ax, (0.35, 0.45), 0.27, 0.35, "Hill-type model\nk$_1$, k$_2$, k$_3$, curv$_{hyp}$,\n"
         "v$_{max}$, c$_0$, c$_{neg}$", fc=LIGHT, fontsize=9)
    _box(ax, (0.72, 0.45), 0.1, 0.35, "× F$_{max}$", fontsize=10)
    _arrow(ax, (0.25, 0.62), (0.35, 0.62))
    ax.text(0.3, 0.68, "activation", ha="center", fontsize=8)
    _arrow(ax, (0.62, 0.62), (0.72, 0.62))
    ax.text(0.67, 0.68, "norm. force", ha="center", fontsize=8)
    _arrow(ax, (0.82, 0.62), (0.95, 0.62))
    ax.text(0.89, 0.68, "force (mN)", ha="center", fontsize=8)
    _arrow(ax, (0.14, 1.1), (0.14, 0.8))
    ax.text(0.5, 0.15, "mechanical simulation: CE and SE lengths and velocities feed back into the Hill model "
            "(isometric or isotonic)", ha="center", fontsize=8)
    _arrow(ax, (0.6, 0.45), (0.42, 0.45), rad=-0.6, color="0.4")
    fig.suptitle("Fig 5.2  Building blocks of the muscle simulations", fontsize=10)
    return _save(fig, path)


SCHEMATICS: dict[str, Callable[[Path | str], Path]] = {
    "fig_2_1": fig_2_1,
    "fig_3_2_schematic": fig_3_2,
    "fig_3_3": fig_3_3,
    "fig_3_5": fig_3_5,
    "fig_3_13_schematic": fig_3_13,
    "fig_5_1": fig_5_1,
    "fig_5_2": fig_5_2,
}


def draw_all(figures_dir: Path | str, keys: list[str] | None = None) -> list[Path]:
    """Draw the schematic figures into ``figures_dir`` as ``<key>.png``."""
    figures_dir = Path(figures_dir)
    out = []
    for key in keys or list(SCHEMATICS):
        if key not in SCHEMATICS:
            raise KeyError(f"no schematic {key!r}; known: {sorted(SCHEMATICS)}")
        out.append(SCHEMATICS[key](figures_dir / f"{key}.png"))
    return out
