"""Figures 3.4-3.16 (example muscle) and 4.1-4.11 (all muscles), each a separate PNG.

Inputs are the pipeline's own outputs: per-animal points tables (extraction), parameter tables and
intermediate tables (fits). Curves are drawn with :mod:`insectmodel.muscle.curves`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from insectmodel.fitting.points import used  # noqa: E402
from insectmodel.plotting import PRINT_DPI, save_figure  # noqa: E402
from insectmodel.muscle.curves import (  # noqa: E402
    FULL_ACTIVATION_FREQUENCY_HZ,
    REST_LENGTH_MM,
    WORKING_RANGE_MM,
    ForceActivation,
    ForceLength,
    ForceVelocity,
    HillCurves,
    PassiveForce,
    SeriesElastic,
)
from insectmodel.muscle.parameters import HillParameters  # noqa: E402

L_PLOT = np.linspace(WORKING_RANGE_MM[0] - 0.05, WORKING_RANGE_MM[1] + 0.05, 200)


FIGURE_DPI = PRINT_DPI


def _save(fig, path) -> Path:
    # print resolution (issue 13: 80 dpi gave 400 x 290 px), labels kept inside the canvas; PNG + SVG twin
    return save_figure(fig, path, dpi=FIGURE_DPI, bbox_inches="tight", pad_inches=0.04)


def _failed(ax, what: str) -> None:
    """Mark a panel whose model curve is missing because its fit failed (issue 13: marked, not left blank)."""
    ax.text(0.03, 0.05, f"{what} fit failed: no model curve", transform=ax.transAxes, color="tab:red", fontsize=7)


def _corner(ax, text, loc: str = "upper right") -> None:
    """The thesis's in-panel note (activation level, fixed parameter) in one corner of the panel."""
    x, ha = (0.97, "right") if loc.endswith("right") else (0.03, "left")
    y, va = (0.95, "top") if loc.startswith("upper") else (0.05, "bottom")
    ax.text(x, y, text, transform=ax.transAxes, ha=ha, va=va, fontsize=8,
            bbox=dict(boxstyle="square,pad=0.2", fc="white", ec="0.5", lw=0.5))


def _partial(p: Mapping[str, float]):
    """Curves that can be built from the finite parameters (None where a fit failed)."""
    g = lambda *ks: all(math.isfinite(p.get(k, math.nan)) for k in ks)  # noqa: E731
    out = {}
    out["passive"] = PassiveForce(p["k1"], p["k2"]) if g("k1", "k2") else None
    out["series"] = SeriesElastic(p["k3"]) if g("k3") else None
    out["activation"] = ForceActivation(p["Fmax"], p["A"], p["B"]) if g("Fmax", "A", "B") else None
    out["length"] = ForceLength(p["curv_hyp"]) if g("curv_hyp") else None
    try:
        out["velocity"] = (ForceVelocity(p["vmax_inf"], p["v0"], p["c_neg"], p.get("c_pos", 0.5))
                           if g("vmax_inf", "v0", "c_neg") else None)
    except ValueError:
        out["velocity"] = None
    return out


def _colors(animals):
    cmap = plt.get_cmap("tab10")
    return {a: cmap(i % 10) for i, a in enumerate(sorted(animals))}


def _levels(pts, curve):
    q = used(pts, curve)
    return sorted(q["activation"].dropna().unique())


# ============================================================================ chapter 3 (example muscle)


def fig_3_4(animal, pts, p, path):
    c = _partial(p)
    q = used(pts, "passive")
    fig, ax = plt.subplots(figsize=(5, 3.6))
    ax.plot(q["length_mm"], q["force_mN"], "s", mfc="none", color="k", label="steady-state passive force")
    if c["passive"]:
        ax.plot(L_PLOT, c["passive"].force(L_PLOT), "-", color="k",
                label=f"eq 3.1: k1={p['k1']:.3g} uN, k2={p['k2']:.3g}/mm")
    else:
        _failed(ax, "eq 3.1")
    ax.set_xlabel("muscle length (mm)")
    ax.set_ylabel("force (mN)")
    ax.set_title(f"Fig 3.4 (muscle {animal}): passive force", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, path)


def fig_3_6(animal, pts, p, inter, path):
    q = used(pts, "quick_release")
    # the thesis's axes (caption of Fig 3.6): L2 - L1 against sqrt(F2) - sqrt(F1); se_step_mm is L1 - L2
    x = -q["se_step_mm"].to_numpy(float)
    y = np.sqrt(q["f2_mN"].to_numpy(float)) - np.sqrt(q["f1_mN"].to_numpy(float))
    fig, ax = plt.subplots(figsize=(5, 3.6))
    # eqs 3.7/3.9 use the shortening releases only (docs/errata.md "Section 3.3.2"); the lengthening ones
    # are drawn apart, not on the fit
    short = q["f2_mN"] < q["f1_mN"]
    for (lev, g), mk in zip(q[short].groupby("activation"), "sDo^v"):
        ax.plot(-g["se_step_mm"], np.sqrt(g["f2_mN"]) - np.sqrt(g["f1_mN"]), mk, mfc="none",
                label=f"{lev * FULL_ACTIVATION_FREQUENCY_HZ:g} Hz")
    g = q[~short]
    if len(g):
        ax.plot(-g["se_step_mm"], np.sqrt(g["f2_mN"]) - np.sqrt(g["f1_mN"]), "x", color="0.6",
                label="lengthening releases (not in eqs 3.7/3.9)")
    x, y = x[short.to_numpy()], y[short.to_numpy()]
    k3l = inter.get("k3_linear")
    if k3l is not None and math.isfinite(k3l):
        xx = np.linspace(np.nanmin(x), max(0, np.nanmax(x)), 10)
        slope = math.sqrt(k3l * 1e3)  # eq 3.9: sqrt(F2) - sqrt(F1) = sqrt(k3) (L2 - L1), F in mN, k3 in N/mm^2
        r2 = 1 - np.nansum((y - slope * x) ** 2) / np.nansum((y - np.nanmean(y)) ** 2)  # R^2 of the drawn line
        ax.plot(xx, slope * xx, "k-", label=f"eq 3.9 fit: k3 = {k3l:.3g} N/mm^2, R^2 = {r2:.2f}")
    else:
        _failed(ax, "eq 3.9")
    if math.isfinite(p.get("k3", math.nan)):
        ax.plot([], [], " ", label=f"eq 3.7 mean (model): k3 = {p['k3']:.3g} N/mm^2")
    ax.axhline(0, color="0.7", lw=0.5)
    ax.axvline(0, color="0.7", lw=0.5)
    ax.set_xlabel("L2 - L1 (mm)")
    ax.set_ylabel("sqrt(F2) - sqrt(F1) (sqrt(mN))")
    ax.set_title(f"Fig 3.6 (muscle {animal}): k3 from the linear fit", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, path)


def fig_3_7(animal, p, path):
    c = _partial(p)
    fig, ax = plt.subplots(figsize=(5, 3.6))
    if c["series"]:
        x = np.linspace(0, c["series"].extension(1.1 * p["Fmax"]) if math.isfinite(p.get("Fmax", math.nan))
                        else 0.15, 100)
        ax.plot(x, c["series"].force(x), "k-", label=f"F = k3 L_SE^2, k3 = {p['k3']:.3g} N/mm^2")
    else:
        _failed(ax, "series elasticity (eq 3.7)")
    ax.set_xlabel("series-elastic extension L_SE (mm)")
    ax.set_ylabel("force (mN)")
    ax.set_title(f"Fig 3.7 (muscle {animal}): series elastic spring", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, path)


def fig_3_9(animal, pts, p, path):
    c = _partial(p)
    q = used(pts, "force_activation")
    fig, ax = plt.subplots(figsize=(5, 3.6))
    ax.plot(q["activation"], q["force_mN"], "s", mfc="none", color="k", label="isometric peaks (twitch, trains)")
    if c["activation"]:
        a = np.linspace(0, 1, 200)
        ax.plot(a, c["activation"].force(a), "k-",
                label=f"eq 3.25: Fmax={p['Fmax']:.3g} mN, A={p['A']:.3g}, B={p['B']:.3g}")
    else:
        _failed(ax, "eq 3.25")
    ax.set_xlabel("activation (frequency / 200 Hz)")
    ax.set_ylabel("force (mN)")
    ax.set_title(f"Fig 3.9 (muscle {animal}): force-activation", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, path)


def fig_3_11(animal, p, inter_df, path, pts=None):
    """Fig 3.11 for the example muscle. Panel a of the thesis replots Guschlbauer et al. (2007)'s data (14
    points per level), which are not part of the recordings: it is drawn from the example muscle's own
    force-length points per activation level with eq 3.26 fitted per level (freq_act of the fits stage; the
    amplitude tied by eq 3.27, as the per-level fits of section 3.3.4 do), and says so."""
    fig, axes = plt.subplots(1, 4, figsize=(16, 3.6))
    f = inter_df[inter_df["quantity"] == "freq_act"]
    a = np.linspace(0.05, 1, 200)
    cv = p.get("curv_hyp", math.nan)
    ax = axes[0]
    Fmax = p.get("Fmax", math.nan)
    q = used(pts, "force_length") if pts is not None else pd.DataFrame()
    if len(q) and math.isfinite(Fmax):
        L = np.linspace(0.8, 2.8, 300)
        for k, lev in enumerate(sorted(q["activation"].dropna().unique())):
            g = q[np.isclose(q["activation"], lev)]
            shade = str(0.45 * k)
            ax.plot(g["length_mm"], g["force_mN"] / Fmax, "s", mfc="none", color=shade, label=f"act {lev:g}")
            fr = f[np.isclose(f["activation"], lev)]["value"]
            if len(fr) and math.isfinite(float(fr.iloc[0])):
                ax.plot(L, ForceLength.shape(L, float(fr.iloc[0])), "-", color=shade)
            else:
                ax.text(0.03, 0.9 - 0.1 * k, f"act {lev:g}: per-level fit failed", color="tab:red",
                        transform=ax.transAxes, fontsize=7)
        ax.legend(fontsize=7)
    else:
        ax.text(0.5, 0.5, "no force-length points or no Fmax", ha="center", transform=ax.transAxes, color="tab:red")
    ax.set_xlabel("muscle length (mm)")
    ax.set_ylabel("normalised force")
    ax.set_title("a) example muscle's points, eq 3.26 per level\n(thesis: Guschlbauer et al. 2007 data)", fontsize=9)
    ax = axes[1]
    ax.plot(f["activation"], f["value"], "s", color="k", label="freq_act fitted per level (eq 3.29)")
    if math.isfinite(cv):
        ax.plot(a, ForceLength(cv).frequency(a), "k-", label=f"hyperbolic fit eq 3.28, curv_hyp={cv:.3g}")
        ax2 = ax.twinx()
        ax2.plot(a, ForceLength(cv).amplitude(a), "--", color="tab:blue")
        ax2.set_ylabel("A_act (eq 3.27)", color="tab:blue")
        ax.plot([], [], "--", color="tab:blue", label="A_act of eq 3.27 (right axis)")
    ax.set_xlabel("activation")
    ax.set_ylabel("freq_act (1/mm)")
    ax.set_title("b) freq_act and A_act vs activation", fontsize=9)
    # below the rising A_act curve, above the flat end of the freq_act hyperbola
    ax.legend(fontsize=6, loc="lower right", bbox_to_anchor=(1.0, 0.1))
    ff = np.linspace(2.5, 3.9, 50)
    axes[2].plot(ff, ForceLength.amplitude_of_frequency(ff, clip=False), "k-")
    axes[2].plot(f["value"], ForceLength.amplitude_of_frequency(f["value"].to_numpy(), clip=False), "s", color="k")
    axes[2].set_xlabel("freq_act (1/mm)")
    axes[2].set_ylabel("A_act")
    axes[2].set_title("c) eq 3.27: A_act = 2.7 - 0.7 freq_act", fontsize=9)
    if math.isfinite(cv):
        L = np.linspace(0.8, 2.8, 300)
        for act in (0.2, 0.3, 0.4, 0.6, 1.0):
            axes[3].plot(L, ForceLength(cv).relative(L, act), label=f"act {act:g}")
    else:
        axes[3].text(0.5, 0.5, "force-length fit failed: no curv_hyp", ha="center", transform=axes[3].transAxes,
                     color="tab:red")
    axes[3].set_xlabel("muscle length (mm)")
    axes[3].set_ylabel("normalised force")
    axes[3].set_title("d) eq 3.29 at any activation", fontsize=9)
    axes[3].legend(fontsize=7)
    fig.suptitle(f"Fig 3.11 (muscle {animal}); panel a from this muscle's recordings, not Guschlbauer et al. "
                 "(2007)'s 14 points per level", fontsize=9)
    fig.subplots_adjust(wspace=0.45, left=0.05, right=0.98, top=0.82, bottom=0.14)
    return _save(fig, path)


def fig_3_12(animal, pts, p, path):
    q = used(pts, "force_length")
    levels = _levels(pts, "force_length")
    Fmax, cv = p.get("Fmax", math.nan), p.get("curv_hyp", math.nan)
    fig, axes = plt.subplots(1, len(levels) + 1, figsize=(4 * (len(levels) + 1), 3.4), squeeze=False)
    L = np.linspace(1.0, 2.0, 200)
    # panel letters as the thesis's caption and text give them: a and b the measured levels (R^2 quoted for
    # 3.12a and 3.12b), d the prediction at activation 1; no panel c is described
    letters = [chr(ord("a") + i) for i in range(len(levels))] + ["d" if len(levels) == 2 else chr(ord("a") + len(levels))]
    for ax, lev, letter in zip(axes[0], levels, letters):
        g = q[np.isclose(q["activation"], lev)]
        ax.plot(g["length_mm"], g["force_mN"] / Fmax, "s", mfc="none", color="k")
        if math.isfinite(cv):
            ax.plot(L, ForceLength(cv).relative(L, lev), "k-")
        else:
            _failed(ax, "force-length (eq 3.29)")
        ax.set_title(f"{letter}) {lev * FULL_ACTIVATION_FREQUENCY_HZ:g} Hz", fontsize=9, loc="left")
        _corner(ax, f"{lev:g}")  # the activation level in the upper right corner, as in the thesis
        ax.set_xlabel("muscle length (mm)")
        ax.set_ylabel("force / Fmax")
    ax = axes[0][-1]
    if math.isfinite(cv) and math.isfinite(Fmax):
        ax.plot(L, Fmax * ForceLength(cv).relative(L, 1.0), "k-")
    else:
        _failed(ax, "force-length or force-activation")
    ax.set_ylim(bottom=0)  # the force axis starts at 0 (issue 13: it started at 100 mN)
    ax.set_title(f"{letters[-1]}) predicted, {FULL_ACTIVATION_FREQUENCY_HZ:g} Hz (not normalised)", fontsize=9,
                 loc="left")
    _corner(ax, "1")
    ax.set_xlabel("muscle length (mm)")
    ax.set_ylabel("force (mN)")
    fig.suptitle(f"Fig 3.12 (muscle {animal}): force-length, curv_hyp = {cv:.3g}", fontsize=9)
    fig.subplots_adjust(wspace=0.35, left=0.06, right=0.98, top=0.84, bottom=0.15)
    return _save(fig, path)


def _fv_points(pts, Fmax):
    q = used(pts, "quick_release")
    out = {}
    for lev, g in q.groupby("activation"):
        out[float(lev)] = (np.r_[0.0, g["velocity_mm_s"].to_numpy(float)],
                           np.r_[g["f1_mN"].mean(), g["f2_mN"].to_numpy(float)] / Fmax)
    return out


def fig_3_14(animal, pts, p, inter_df, path):
    Fmax = p.get("Fmax", math.nan)
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    s = inter_df[inter_df["quantity"] == "s"].set_index("activation")["value"]
    vm = inter_df[inter_df["quantity"] == "vmax"].set_index("activation")["value"]
    for (lev, (v, y)), mk in zip(sorted(_fv_points(pts, Fmax).items()), "soD^v"):
        sh = v >= 0
        (line,) = ax.plot(v[sh], y[sh], mk, mfc="none", label=f"{lev * FULL_ACTIVATION_FREQUENCY_HZ:g} Hz")
        if lev in vm.index:
            vv = np.linspace(0, vm[lev], 50)
            ax.plot(vv, s[lev] * ForceVelocity.shortening(vv, vm[lev]), "--", color=line.get_color())
        else:
            _failed(ax, f"{lev * FULL_ACTIVATION_FREQUENCY_HZ:g} Hz eq 3.34")
    ax.set_xlabel("shortening velocity (mm/s)")
    ax.set_ylabel("force / Fmax")
    ax.set_title(f"Fig 3.14 (muscle {animal}): eq 3.34 per activation (c_pos = 0.5)", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, path)


def fig_3_15(animal, p, inter_df, path):
    vm = inter_df[inter_df["quantity"] == "vmax"]
    fig, ax = plt.subplots(figsize=(5, 3.6))
    ax.plot(vm["activation"], vm["value"], "s", color="k", label="vmax from eq 3.34 fits")
    c = _partial(p)
    if c["velocity"]:
        a = np.linspace(0, 1.2, 200)
        ax.plot(a, c["velocity"].vmax(a), "k-", label=f"eq 3.35: vmax_inf = {p['vmax_inf']:.3g} mm/s")
    else:
        _failed(ax, "eq 3.35")
    ax.set_xlabel("activation")
    ax.set_ylabel("vmax (mm/s)")
    ax.set_title(f"Fig 3.15 (muscle {animal}): vmax vs activation", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, path)


def fig_3_16(animal, pts, p, path):
    """Force-velocity model at each measured activation level and predicted at activation 1 (Fig 3.16):
    solid over the velocities with data, dashed beyond (the thesis's convention); a branch whose fit
    failed is not drawn and the panel says so."""
    Fmax = p.get("Fmax", math.nan)
    data = _fv_points(pts, Fmax)
    levels = sorted(data) + [1.0]
    fa_ok = all(math.isfinite(p.get(k, math.nan)) for k in ("Fmax", "A", "B"))
    short_ok = fa_ok and math.isfinite(p.get("vmax_inf", math.nan))
    long_ok = short_ok and all(math.isfinite(p.get(k, math.nan)) for k in ("v0", "c_neg"))
    fv = (ForceVelocity(p["vmax_inf"], p["v0"] if long_ok else 1.0, p["c_neg"] if long_ok else -1.5,
                        p.get("c_pos", 0.5)) if short_ok else None)
    fa = ForceActivation(p["Fmax"], p["A"], p["B"]) if fa_ok else None
    v_len = np.concatenate([v[v < 0] for v, _ in data.values()]) if data else np.array([])
    v_lo = -max(1.5 * float(np.abs(v_len).max()) if v_len.size else 0.5, 0.5)
    fig, axes = plt.subplots(1, len(levels), figsize=(2.6 * len(levels), 2.9), squeeze=False)
    for ax, lev in zip(axes[0], levels):
        vm = fv.vmax(lev) if fv else math.nan
        if lev in data:
            v, y = data[lev]
            ax.plot(v, y, "s", mfc="none", color="k", ms=4)
            d_lo, d_hi = float(v.min()), float(v.max())
        else:
            d_lo = d_hi = 0.0
        notes = []
        if fv is not None:
            g = fa.relative(lev)
            vs = np.linspace(0, vm, 200)
            ys = g * fv.relative(vs, lev)
            inside = vs <= d_hi
            ax.plot(vs[inside], ys[inside], "k-", lw=1)
            ax.plot(vs[~inside], ys[~inside], "k--", lw=1)
            if long_ok:
                vl = np.linspace(v_lo, 0, 200)
                yl = g * fv.relative(vl, lev)
                inside = vl >= d_lo
                ax.plot(vl[inside], yl[inside], "k-", lw=1)
                ax.plot(vl[~inside], yl[~inside], "k--", lw=1)
                if levels.index(lev) == 2 and lev in data:
                    # the thesis's inset in panel c: the transition from lengthening to shortening
                    w = 0.25 * max(abs(d_lo), d_hi, 0.2)
                    ins = ax.inset_axes([0.45, 0.3, 0.5, 0.4])
                    vi = np.linspace(-w, w, 200)
                    ins.plot(vi, g * fv.relative(vi, lev), "k-", lw=0.8)
                    near = np.abs(data[lev][0]) <= w
                    ins.plot(data[lev][0][near], data[lev][1][near], "s", mfc="none", color="k", ms=3)
                    ins.axvline(0, color="0.7", lw=0.5)
                    ins.set_xlim(-w, w)
                    ins.tick_params(labelsize=5)
                    ins.set_title("inset: around v = 0", fontsize=5)
            else:
                notes.append("lengthening fit failed")
        else:
            notes.append("force-velocity fit failed")
        if notes:
            ax.text(0.03, 0.05, "\n".join(notes), transform=ax.transAxes, color="tab:red", fontsize=7)
        ax.axvline(0, color="0.7", lw=0.5)
        ax.set_xlim(v_lo, max(vm if math.isfinite(vm) else 1.0, 0.5) * 1.05)
        ax.set_ylim(bottom=0)
        ax.text(0.97, 0.95, f"{lev:g}", transform=ax.transAxes, ha="right", va="top", fontsize=8)
        ax.set_title(chr(ord("a") + levels.index(lev)) + (" (predicted)" if lev not in data else ""), fontsize=8,
                     loc="left")
        ax.set_xlabel("velocity (mm/s)", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0][0].set_ylabel("normalised force (F/Fmax)", fontsize=8)
    fig.suptitle(f"Fig 3.16 (muscle {animal}): force-velocity model (eqs 3.30-3.35) with data", fontsize=9)
    fig.subplots_adjust(wspace=0.3, left=0.07, right=0.98, top=0.82, bottom=0.18)
    return _save(fig, path)


def chapter_3_figures(animal, pts, params: Mapping[str, float], inter_df: pd.DataFrame, folder) -> list[Path]:
    folder = Path(folder)
    inter = {r.quantity: r.value for r in inter_df.itertuples() if not math.isfinite(r.activation)}
    return [fig_3_4(animal, pts, params, folder / "fig_3_4.png"),
            fig_3_6(animal, pts, params, inter, folder / "fig_3_6.png"),
            fig_3_7(animal, params, folder / "fig_3_7.png"),
            fig_3_9(animal, pts, params, folder / "fig_3_9.png"),
            fig_3_11(animal, params, inter_df, folder / "fig_3_11.png", pts),
            fig_3_12(animal, pts, params, folder / "fig_3_12.png"),
            fig_3_14(animal, pts, params, inter_df, folder / "fig_3_14.png"),
            fig_3_15(animal, params, inter_df, folder / "fig_3_15.png"),
            fig_3_16(animal, pts, params, folder / "fig_3_16.png")]


# ============================================================================ chapter 4 (all muscles)


def _legend(fig, colors, failed=()):
    """The key of all chapter-4 figures (Fig 4.1: 'used in all following figures'); a muscle whose fit failed
    keeps its entry, marked, so that a missing curve is not mistaken for a muscle left out."""
    handles = [plt.Line2D([], [], color=c, label=a if a not in failed else f"{a}: fit failed, no curve",
                          ls="-" if a not in failed else ":") for a, c in colors.items()]
    leg = fig.legend(handles=handles, loc="center right", fontsize=7, title="muscle")
    for text, a in zip(leg.get_texts(), colors):
        if a in failed:
            text.set_color("tab:red")


def fig_4_1(m: pd.DataFrame, points, path):
    col = _colors(m.index)
    fig, ax = plt.subplots(figsize=(6, 4))
    L = np.linspace(*WORKING_RANGE_MM, 100)
    failed = []
    for a, p in m.iterrows():
        c = _partial(p)
        if c["passive"]:
            ax.plot(L, c["passive"].force(L), color=col[a])
        else:
            failed.append(a)
        if a in points:
            q = used(points[a], "passive")
            ax.plot(q["length_mm"], q["force_mN"], "s", mfc="none", color=col[a], ms=4)
    ax.set_xlabel("fibre length (mm)")
    ax.set_ylabel("passive force (mN)")
    ax.set_title("Fig 4.1: passive force curves", fontsize=9)
    _legend(fig, col, failed)
    fig.subplots_adjust(right=0.85)
    return _save(fig, path)


def fig_4_2(m, path):
    col = _colors(m.index)
    fig, ax = plt.subplots(figsize=(6, 4))
    failed = []
    for a, p in m.iterrows():
        c = _partial(p)
        if c["series"] and math.isfinite(p["Fmax"]):
            x = np.linspace(0, c["series"].extension(p["Fmax"]), 100)
            ax.plot(x, c["series"].force(x), color=col[a])
        else:
            failed.append(a)
    ax.set_xlabel("series-elastic extension (mm)")
    ax.set_ylabel("force (mN)")
    ax.set_title("Fig 4.2: series elasticity (up to each muscle's Fmax)", fontsize=9)
    _legend(fig, col, failed)
    fig.subplots_adjust(right=0.85)
    return _save(fig, path)


def fig_4_3(m, path):
    col = _colors(m.index)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    a = np.linspace(0, 1, 200)
    half, fmax = {}, {}
    for an, p in m.iterrows():
        c = _partial(p)
        if c["activation"]:
            axes[0].plot(a, c["activation"].relative(a), color=col[an])
            axes[1].plot(a, c["activation"].force(a), color=col[an])
            half[an], fmax[an] = c["activation"].half_max_activation(), float(c["activation"].force(0.9))
    failed = [an for an in m.index if an not in half]
    # the thesis names the two extreme curves in a ('G' and 'B': earliest and latest half-maximal force) and
    # marks the outlying bottom curve in b with an asterisk (muscle J); here the same roles, computed
    # sorted: a set of names iterates in the process's string-hash order, which moved the two labels in the SVG
    for an in sorted({min(half, key=half.get), max(half, key=half.get)}) if half else ():
        axes[0].annotate(an, (half[an], 0.5), xytext=(-10 if half[an] == min(half.values()) else 6, 4),
                         textcoords="offset points", fontsize=8, color=col[an], fontweight="bold")
    if fmax:
        low = min(fmax, key=fmax.get)
        axes[1].annotate(f"* ({low})", (0.9, fmax[low]), xytext=(0, 5), textcoords="offset points", fontsize=9,
                         color=col[low], ha="center", va="bottom")
    axes[0].axhline(0.5, color="0.7", lw=0.5)
    axes[0].set_ylabel("force / Fmax")
    axes[1].set_ylabel("force (mN)")
    for ax, t in zip(axes, ("a) normalised", "b) absolute")):
        ax.set_xlabel("activation")
        ax.set_title(t, fontsize=9)
    fig.suptitle("Fig 4.3: force-activation curves (eq 3.25)", fontsize=9)
    _legend(fig, col, failed)
    fig.subplots_adjust(right=0.88, wspace=0.3)
    return _save(fig, path)


ACTS_4_4 = (0.2, 0.4, 1.0)


def fig_4_4(m, path, acts=ACTS_4_4):
    col = _colors(m.index)
    fig, axes = plt.subplots(len(acts), 2, figsize=(9, 2.6 * len(acts)), squeeze=False)
    L = np.linspace(1.0, 2.4, 200)
    failed = [an for an, p in m.iterrows() if not (math.isfinite(p["curv_hyp"]) and math.isfinite(p["Fmax"]))]
    for i, act in enumerate(acts):
        for an, p in m.iterrows():
            if not math.isfinite(p["curv_hyp"]):
                continue
            y = ForceLength(p["curv_hyp"]).relative(L, act)
            axes[i][0].plot(L, y, color=col[an])
            if math.isfinite(p["Fmax"]):
                axes[i][1].plot(L, p["Fmax"] * y, color=col[an])
        axes[i][0].set_ylabel("force / Fmax")
        axes[i][1].set_ylabel("force (mN)")
        for j in (0, 1):  # the thesis's panels a1-c1 (normalised) and a2-c2 (absolute), activation upper right
            axes[i][j].set_title(f"{chr(ord('a') + i)}{j + 1})", fontsize=9, loc="left")
            _corner(axes[i][j], f"{act:g}")
    cv = [float(p["curv_hyp"]) for _, p in m.iterrows() if math.isfinite(p["curv_hyp"])]
    if cv:
        # the thesis's arrow in a1: the peak of the normalised curve shifts to the left as activation rises
        # (median curv_hyp; from the peak at the first level to the peak at the last)
        fl = ForceLength(float(np.median(cv)))
        peak = {act: float(L[np.argmax(fl.relative(L, act))]) for act in (acts[0], acts[-1])}
        ax = axes[0][0]
        lo, hi = ax.get_ylim()
        ax.set_ylim(lo, hi + 0.25 * (hi - lo))  # headroom above the curves for the arrow
        y = hi + 0.1 * (hi - lo)
        ax.annotate("", xy=(peak[acts[-1]], y), xytext=(peak[acts[0]], y), arrowprops=dict(arrowstyle="->", color="0.3"))
        ax.text(peak[acts[-1]] - 0.03, y, f"peak: act {acts[0]:g} to {acts[-1]:g}", ha="right", va="center",
                fontsize=7, color="0.3")
    for ax in axes[-1]:
        ax.set_xlabel("fibre length (mm)")
    fig.suptitle("Fig 4.4: force-length curves, normalised (left) and absolute (right)", fontsize=9)
    _legend(fig, col, failed)
    fig.subplots_adjust(right=0.88, wspace=0.3, hspace=0.35, top=0.93)
    return _save(fig, path)


def fig_4_5(m, path):
    col = _colors(m.index)
    fig, ax = plt.subplots(figsize=(6, 4))
    a = np.linspace(0, 1, 200)
    failed = []
    for an, p in m.iterrows():
        if math.isfinite(p["vmax_inf"]):
            fv = ForceVelocity(p["vmax_inf"], 1.0, -2.0)  # v0, c_neg do not enter vmax(act)
            ax.plot(a, fv.vmax(a), color=col[an])
        else:
            failed.append(an)
    ax.set_xlabel("activation")
    ax.set_ylabel("vmax (mm/s)")
    ax.set_title("Fig 4.5: vmax vs activation (eq 3.35)", fontsize=9)
    _legend(fig, col, failed)
    fig.subplots_adjust(right=0.85)
    return _save(fig, path)


def fig_4_6(m, points, path, acts=(0.2, 0.3, 0.4, 1.0)):
    col = _colors(m.index)
    fig, axes = plt.subplots(len(acts), 2, figsize=(9, 2.4 * len(acts)), squeeze=False)
    failed = [an for an, p in m.iterrows() if not (_partial(p)["velocity"] and _partial(p)["activation"])]
    for i, act in enumerate(acts):
        for an, p in m.iterrows():
            c = _partial(p)
            if not (c["velocity"] and c["activation"]):
                continue
            v = np.linspace(-3, c["velocity"].vmax(act), 200)
            y = c["activation"].relative(act) * c["velocity"].relative(v, act)
            axes[i][0].plot(v, y, color=col[an])
            axes[i][1].plot(v, p["Fmax"] * y, color=col[an])
            if an in points:
                q = used(points[an], "quick_release")
                g = q[np.isclose(q["activation"], act)]
                axes[i][0].plot(g["velocity_mm_s"], g["f2_mN"] / p["Fmax"], "s", mfc="none", color=col[an], ms=3)
                axes[i][1].plot(g["velocity_mm_s"], g["f2_mN"], "s", mfc="none", color=col[an], ms=3)
        axes[i][0].set_ylabel("force / Fmax")
        axes[i][1].set_ylabel("force (mN)")
        for j in (0, 1):  # panels a1-d1 (normalised, left), a2-d2 (absolute, right); activation upper right
            axes[i][j].set_title(f"{chr(ord('a') + i)}{j + 1})" + (" predicted" if i == len(acts) - 1 else ""),
                                 fontsize=9, loc="left")
            _corner(axes[i][j], f"{act:g}")
            axes[i][j].axvline(0, color="0.7", lw=0.5)
    for ax in axes[-1]:
        ax.set_xlabel("contraction velocity (mm/s, shortening > 0)")
    fig.suptitle("Fig 4.6: force-velocity curves, normalised (left) and absolute (right)", fontsize=9)
    _legend(fig, col, failed)
    fig.subplots_adjust(right=0.88, wspace=0.3, hspace=0.35, top=0.94)
    return _save(fig, path)


def power_law_fit(k2, k1):
    """k1 = a * k2^b by a straight line in log-log coordinates; returns (a, b, R^2 in log space)."""
    x, y = np.log(np.asarray(k2, float)), np.log(np.asarray(k1, float))
    ok = np.isfinite(x) & np.isfinite(y)
    b, lna = np.polyfit(x[ok], y[ok], 1)
    r = np.corrcoef(x[ok], y[ok])[0, 1]
    return math.exp(lna), float(b), float(r * r)


def fig_4_7(m, path):
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    ok = m[["k1", "k2"]].dropna()
    axes[0].plot(ok["k2"], ok["k1"], "s", color="k")
    for an, r in ok.iterrows():
        axes[0].annotate(an, (r["k2"], r["k1"]), fontsize=7, xytext=(3, 3), textcoords="offset points")
    if len(ok) >= 3:
        a, b, r2 = power_law_fit(ok["k2"], ok["k1"])
        xx = np.linspace(ok["k2"].min(), ok["k2"].max(), 100)
        # the thesis notes "equation and R value" on top (R of the log-log line, negative for a falling power law)
        axes[0].plot(xx, a * xx**b, "k-", label=f"k1 = {a:.3g} k2^{b:.3g} (R = {math.copysign(math.sqrt(r2), b):.2f})")
        axes[0].legend(fontsize=7)
    axes[0].set_xlabel("k2 (1/mm)")
    axes[0].set_ylabel("k1 (uN)")
    axes[0].set_title("a) k1 vs k2", fontsize=9)
    L = np.linspace(*WORKING_RANGE_MM, 100)
    if len(ok) >= 2:
        pick = {ok["k1"].idxmax(), ok["k1"].idxmin(), ok["k2"].idxmax(), ok["k2"].idxmin()}
        for an in sorted(pick):
            axes[1].plot(L, PassiveForce(ok.loc[an, "k1"], ok.loc[an, "k2"]).force(L), label=an)
        hi = PassiveForce(ok["k1"].max(), ok["k2"].max()).force(L)
        lo = PassiveForce(ok["k1"].min(), ok["k2"].min()).force(L)
        axes[1].plot(L, hi, "k--", label="max k1, max k2")
        axes[1].plot(L, lo, "k--", lw=0.8, label="min k1, min k2")  # both dashed, as in the thesis
        axes[1].fill_between(L, lo, hi, color="0.9")
        axes[1].set_yscale("log")
        axes[1].legend(fontsize=7)
    axes[1].set_xlabel("fibre length (mm)")
    axes[1].set_ylabel("passive force (mN)")
    axes[1].set_title("b) area covered with and without the correlation", fontsize=9)
    fig.suptitle("Fig 4.7: correlation of k1 and k2", fontsize=9)
    fig.subplots_adjust(wspace=0.3)
    return _save(fig, path)


def force_difference_fa(A, B, a1=0.2, a2=0.4):
    """Normalised force difference FA(a2) - FA(a1) of eq 3.25 (Figs 4.8a, 4.9)."""
    f = lambda a: np.exp(-np.exp(-np.asarray(A) * (a - np.asarray(B))))  # noqa: E731  eq 3.25
    return f(a2) - f(a1)


def force_difference_fl(curv, L=REST_LENGTH_MM, a1=0.2, a2=0.4):
    """Normalised force difference FL(L, a2) - FL(L, a1) of eqs 3.27-3.29 at rest length (Figs 4.8b, 4.10)."""
    curv = np.atleast_1d(np.asarray(curv, float))
    return np.array([ForceLength(c).relative(L, a2) - ForceLength(c).relative(L, a1) for c in curv])


def fig_4_8(animal, p, path):
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    a = np.linspace(0, 1, 200)
    if all(math.isfinite(p[k]) for k in ("A", "B")):
        fa = ForceActivation(1.0, p["A"], p["B"])
        axes[0].plot(a, fa.relative(a), "k-")
        for x in (0.2, 0.4):
            axes[0].plot(x, fa.relative(x), "s", color="k")
        axes[0].annotate("", xy=(0.45, fa.relative(0.4)), xytext=(0.45, fa.relative(0.2)),
                         arrowprops=dict(arrowstyle="<->"))
    axes[0].set_xlabel("activation")
    axes[0].set_ylabel("force / Fmax")
    axes[0].set_title("a) force-activation at rest length", fontsize=9)
    if math.isfinite(p["curv_hyp"]):
        L = np.linspace(1.0, 2.2, 200)
        fl = ForceLength(p["curv_hyp"])
        for x in (0.2, 0.4):
            (line,) = axes[1].plot(L, fl.relative(L, x))
            # the activation level on the right hand side of panel b, as in the thesis
            axes[1].annotate(f"{x:g}", (L[-1], float(fl.relative(L[-1], x))), xytext=(4, 0),
                             textcoords="offset points", va="center", fontsize=8, color=line.get_color())
        axes[1].annotate("", xy=(REST_LENGTH_MM, fl.relative(REST_LENGTH_MM, 0.4)),
                         xytext=(REST_LENGTH_MM, fl.relative(REST_LENGTH_MM, 0.2)), arrowprops=dict(arrowstyle="<->"))
        axes[1].axvline(REST_LENGTH_MM, color="0.7", lw=0.5)
        axes[1].set_xlim(L[0] - 0.05, L[-1] + 0.12)
    axes[1].set_xlabel("fibre length (mm)")
    axes[1].set_ylabel("force / Fmax")
    axes[1].set_title("b) force-length at act 0.2 and 0.4", fontsize=9)
    fig.suptitle(f"Fig 4.8 (muscle {animal}): the force difference at rest length appears in both curves",
                 fontsize=9)
    return _save(fig, path)


def fig_4_9(m, path):
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    A_med, B_med = float(np.nanmedian(m["A"])), float(np.nanmedian(m["B"]))
    A = np.linspace(2, 20, 200)
    B = np.linspace(0, 0.8, 200)
    axes[0].plot(A, force_difference_fa(A, B_med), "k-")
    axes[0].axvspan(np.nanmin(m["A"]), np.nanmax(m["A"]), color="0.9")
    axes[0].set_xlabel("A")
    axes[0].set_title("a) varying A", fontsize=9, loc="left")
    _corner(axes[0], f"B = {B_med:.3g}", "upper left")  # the fixed value in the top left corner, as in the thesis
    axes[1].plot(B, force_difference_fa(A_med, B), "k-")
    axes[1].axvspan(np.nanmin(m["B"]), np.nanmax(m["B"]), color="0.9")
    axes[1].set_xlabel("B")
    axes[1].set_title("b) varying B", fontsize=9, loc="left")
    _corner(axes[1], f"A = {A_med:.3g}", "upper left")
    for ax in axes:
        ax.set_ylabel("force difference FA(0.4) - FA(0.2) (F/Fmax)")
    fig.suptitle("Fig 4.9: effect of A and B on the force difference (shaded: range across muscles)", fontsize=9)
    return _save(fig, path)


def fig_4_10(m, path):
    fig, ax = plt.subplots(figsize=(6, 4))
    c = np.linspace(1.5, 10, 200)
    ax.plot(c, force_difference_fl(c), "k-")
    ax.axvspan(np.nanmin(m["curv_hyp"]), np.nanmax(m["curv_hyp"]), color="0.9")
    ax.set_xlabel("curv_hyp")
    ax.set_ylabel("force difference FL(0.4) - FL(0.2) at rest length (F/Fmax)")
    ax.set_title("Fig 4.10: effect of curv_hyp on the force difference (shaded: range across muscles)", fontsize=9)
    return _save(fig, path)


def fig_4_11(m, spearman: pd.DataFrame, path):
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    sp = {(r.parameter_a, r.parameter_b): r for r in spearman.itertuples()}
    for ax, k in zip(axes, ("A", "B")):
        ax.plot(m["curv_hyp"], m[k], "s", color="k")
        for an, r in m.iterrows():
            ax.annotate(an, (r["curv_hyp"], r[k]), fontsize=7, xytext=(3, 3), textcoords="offset points")
        r = sp.get((k, "curv_hyp")) or sp.get(("curv_hyp", k))
        if r is not None:
            ax.set_title(f"{'ab'[k == 'B']}) {k} vs curv_hyp: Spearman rho = {r.rho:.2f}, p = {r.p:.2g}", fontsize=9)
        ax.set_xlabel("curv_hyp")
        ax.set_ylabel(k)
    fig.suptitle("Fig 4.11: correlations of A, B and curv_hyp", fontsize=9)
    return _save(fig, path)


def chapter_4_figures(m: pd.DataFrame, points: Mapping[str, pd.DataFrame], spearman: pd.DataFrame,
                      example: str, folder) -> list[Path]:
    folder = Path(folder)
    ex = m.loc[example] if example in m.index else m.iloc[0]
    return [fig_4_1(m, points, folder / "fig_4_1.png"), fig_4_2(m, folder / "fig_4_2.png"),
            fig_4_3(m, folder / "fig_4_3.png"), fig_4_4(m, folder / "fig_4_4.png"),
            fig_4_5(m, folder / "fig_4_5.png"), fig_4_6(m, points, folder / "fig_4_6.png"),
            fig_4_7(m, folder / "fig_4_7.png"), fig_4_8(str(ex.name), ex, folder / "fig_4_8.png"),
            fig_4_9(m, folder / "fig_4_9.png"), fig_4_10(m, folder / "fig_4_10.png"),
            fig_4_11(m, spearman, folder / "fig_4_11.png")]


__all__ = ["chapter_3_figures", "chapter_4_figures", "power_law_fit", "force_difference_fa", "force_difference_fl",
           "HillCurves", "HillParameters"]
