"""Figures 2.2-2.5 (activations, joint angles, tarsus coordinates) and the robustness plot."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from insectmodel.plotting import PRINT_DPI, save_figure  # noqa: E402
from insectmodel.stepping.muscles import MUSCLE_LONG, MUSCLE_NAMES  # noqa: E402

FIGURE_OF_CONDITION = {
    "middle_sideways": "fig_2_2",
    "middle_forward": "fig_2_3",
    "front_forward": "fig_2_4",
    "hind_forward": "fig_2_5",
}
TITLE = {
    "middle_sideways": "Middle leg, sideways stepping",
    "middle_forward": "Middle leg, forward stepping",
    "front_forward": "Front leg, forward stepping",
    "hind_forward": "Hind leg, forward stepping",
}
# thesis figure order: protractor, retractor, levator, depressor, flexor, extensor
FIG_MUSCLES = ("pro", "ret", "lev", "dep", "flx", "ext")


# print resolution (issue 13: the Figs 2.2-2.5 were 825 x 1210 px at 110 dpi)
FIGURE_DPI = PRINT_DPI


def save_png(fig, path: str | Path, dpi: float = FIGURE_DPI):
    save_figure(fig, path, dpi=dpi)  # PNG + SVG twin


def kinematics_figure(run: pd.DataFrame, condition: str, t_start: float, t_end: float):
    """Twelve traces like Figs 2.2-2.5: six activations, alpha, beta, gamma, tarsus x, y, z."""
    w = run[(run["time_s"] >= t_start) & (run["time_s"] <= t_end)]
    rows = [(f"act_{m}", MUSCLE_LONG[m], "a.u.") for m in FIG_MUSCLES]
    rows += [("alpha_deg", "α (TC)", "deg"), ("beta_deg", "β (CT)", "deg"), ("gamma_deg", "γ (FT)", "deg")]
    rows += [("tarsus_x_mm", "tarsus x", "mm"), ("tarsus_y_mm", "tarsus y", "mm"), ("tarsus_z_mm", "tarsus z", "mm")]
    fig, axes = plt.subplots(len(rows), 1, figsize=(7.5, 11), sharex=True)
    for ax, (col, label, unit) in zip(axes, rows):
        color = "tab:red" if col.startswith("act_") else ("tab:blue" if col.endswith("deg") else "tab:green")
        ax.plot(w["time_s"], w[col], lw=0.9, color=color)
        ax.set_ylabel(f"{label}\n[{unit}]", rotation=0, ha="right", va="center", fontsize=7)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3, lw=0.4)
        stance = w["ground_contact"].to_numpy() > 0
        if stance.any():
            ax.fill_between(w["time_s"], 0, 1, where=stance, transform=ax.get_xaxis_transform(),
                            color="0.85", lw=0, zorder=0)
    axes[-1].set_xlabel("simulated time [s]")
    number = FIGURE_OF_CONDITION.get(condition)
    title = TITLE.get(condition, condition)
    title = f"{title} (grey: ground contact)"
    fig.suptitle(f"Fig {number[4:].replace('_', '.')}: {title}" if number else title, fontsize=10)
    fig.tight_layout(h_pad=0.2)
    return fig


def robustness_figure(table: pd.DataFrame):
    """Conformity and cycle count vs relative noise level, one panel per noise type."""
    from insectmodel import reference

    thesis = reference.item("noise_tolerance_chapter_2")
    thesis_level = {"angle": thesis["joint_angle_rel"], "activation": thesis["muscle_activation_rel"]}
    kinds = sorted(table["noise"].unique())
    fig, axes = plt.subplots(1, len(kinds), figsize=(5 * len(kinds), 3.6), squeeze=False)
    for ax, kind in zip(axes[0], kinds):
        sub = table[table["noise"] == kind]
        for i, (cond, g) in enumerate(sub.groupby("condition", sort=True)):
            agg = dict(conformity=("conformity", "mean"), stable=("stable", "mean"))
            if "strict_conformity" in g:
                agg["strict"] = ("strict_conformity", "mean")
            g = g.groupby("level", sort=True).agg(**agg)
            ax.plot(g.index * 100, g["stable"], marker="o", color=f"C{i}", label=f"{cond}: stable runs (thesis)")
            ax.plot(g.index * 100, g["conformity"], ls=":", color=f"C{i}", lw=1, label=f"{cond}: conformity")
            if "strict" in g:
                ax.plot(g.index * 100, g["strict"], ls="--", color=f"C{i}", lw=1, label=f"{cond}: strict conformity")
        ax.axvline(100 * thesis_level[kind], color="0.4", ls="--", lw=1, label="thesis: tolerated")
        ax.set_xlabel(f"{kind} noise [% relative s.d.]")
        ax.set_ylabel("fraction (mean over seeds)")
        ax.set_ylim(-0.05, 1.05)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=5)
    fig.suptitle("Robustness of stepping to sensory (angle) and motor (activation) noise (section 2.4.3.1)",
                 fontsize=9)
    fig.tight_layout()
    return fig


def working_point_figure(oat: pd.DataFrame, maps: pd.DataFrame, summary: pd.DataFrame):
    """Per condition: the one-at-a-time box (parameter x level, normal loop or not) and the two-parameter map."""
    import numpy as np

    conds = list(summary["condition"])
    fig, axes = plt.subplots(len(conds), 2, figsize=(10, 1.2 + 3.6 * len(conds)), squeeze=False,
                             gridspec_kw={"width_ratios": [1.4, 1]})
    cmap = matplotlib.colors.ListedColormap(["#d9534f", "#5cb85c"])
    for row, cond in zip(axes, conds):
        g = oat[(oat.condition == cond) & (oat.parameter != "default")]
        params = list(dict.fromkeys(g["parameter"]))
        levels = sorted(g["level"].unique())
        z = np.full((len(params), len(levels)), np.nan)
        for _, r in g.iterrows():
            z[params.index(r["parameter"]), levels.index(r["level"])] = float(bool(r["normal_loop"]))
        ax = row[0]
        ax.imshow(z, aspect="auto", cmap=cmap, vmin=0, vmax=1, interpolation="nearest")
        ax.set_yticks(range(len(params)), params, fontsize=5)
        ax.set_xticks(range(len(levels)), [f"{100 * lv:+.0f} %" for lv in levels], fontsize=7)
        s = summary[summary.condition == cond].iloc[0]
        ax.set_title(f"{cond}: one at a time, {100 * s['fraction_normal_one_at_a_time']:.0f} % normal loop "
                     "(green)", fontsize=8)
        ax = row[1]
        m = maps[maps.condition == cond]
        if len(m):
            l1 = sorted(m["level_1"].unique())
            l2 = sorted(m["level_2"].unique())
            zz = np.full((len(l2), len(l1)), np.nan)
            for _, r in m.iterrows():
                zz[l2.index(r["level_2"]), l1.index(r["level_1"])] = float(bool(r["normal_loop"]))
            ax.imshow(zz, origin="lower", cmap=cmap, vmin=0, vmax=1, interpolation="nearest")
            ax.set_xticks(range(len(l1)), [f"{100 * v:+.0f}" for v in l1], fontsize=7)
            ax.set_yticks(range(len(l2)), [f"{100 * v:+.0f}" for v in l2], fontsize=7)
            ax.set_xlabel(f"{m['parameter_1'].iloc[0]} [%]", fontsize=7)
            ax.set_ylabel(f"{m['parameter_2'].iloc[0]} [%]", fontsize=7)
            ax.set_title(f"two most sensitive: {100 * s['fraction_normal_map']:.0f} % normal loop", fontsize=8)
        else:
            ax.axis("off")
    fig.suptitle("Working-point map: normal loop of Tables 2.6/2.8/2.10/2.12 under +-30 % parameter changes",
                 fontsize=9)
    fig.tight_layout()
    return fig
