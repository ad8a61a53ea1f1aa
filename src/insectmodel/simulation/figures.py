"""Figures of chapter 5 (Figs 5.3-5.10 and the per-animal trace plots). Matplotlib, Agg, PNG."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from insectmodel.plotting import PRINT_DPI, save_figure  # noqa: E402
from insectmodel.simulation.configurations import CONFIGURATIONS, LABELS  # noqa: E402

REC = dict(color="0.6", lw=1.2, label="recorded")
SIM = dict(color="k", lw=0.9, label="simulated")
PARADIGM_STYLE = {"IM_fixed": ("o", "k"), "IM_phys": ("x", "0.35"), "IT_phys": ("+", "0.6")}


def _layout(fig, top=0.9, bottom=0.1, left=0.07, right=0.98, wspace=0.3, hspace=0.45) -> None:
    """Fixed margins (tight_layout costs more than drawing these figures)."""
    fig.subplots_adjust(left=left, right=right, bottom=bottom, top=top, wspace=wspace, hspace=hspace)


FIGURE_DPI = PRINT_DPI  # thesis figures at print resolution (issue 13), labels kept inside the canvas
DIAGNOSTIC_DPI = 100  # the per-animal overview of every trial (no thesis figure)


def _save(fig, path, dpi: float = FIGURE_DPI) -> None:
    save_figure(fig, path, dpi=dpi, bbox_inches="tight", pad_inches=0.04)  # PNG + SVG twin


def _ylabel(channel: str) -> str:
    return "position (mm)" if channel == "length_mm" else "force (mN)"


def _trial_order(df: pd.DataFrame) -> list[str]:
    order = {"IM_fixed": 0, "IM_phys": 1, "IT_phys": 2}
    keys = df[["trial_id", "paradigm", "label"]].drop_duplicates()
    keys = keys.assign(o=keys["paradigm"].map(order), f=keys["label"].str.extract(r"(\d+)")[0].astype(float))
    return keys.sort_values(["o", "f", "trial_id"])["trial_id"].tolist()


def animal_traces(traces: pd.DataFrame, err: pd.DataFrame, path) -> None:
    """Every chapter-5 trial of one animal: recording vs the muscle-specific simulation."""
    ids = _trial_order(traces)
    n = len(ids)
    ncol = 4
    nrow = int(np.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.2 * ncol, 2.3 * nrow), squeeze=False)
    e = err[err["configuration"] == "muscle_specific"].set_index("trial_id")["nrmsd_pct"]
    for ax, tid in zip(axes.flat, ids):
        d = traces[traces["trial_id"] == tid]
        ax.plot(d["t_s"], d["recorded"], **REC)
        ax.plot(d["t_s"], d["muscle_specific"], **SIM)
        ax.set_title(f"{d['paradigm'].iloc[0]} {d['label'].iloc[0]} ({tid}): {e.get(tid, np.nan):.1f} %", fontsize=8)
        ax.set_ylabel(_ylabel(d["channel"].iloc[0]), fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes.flat[n:]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(f"Muscle {traces['animal'].iloc[0]}: recordings (gray) vs muscle-specific simulation (black), NRMSD")
    _layout(fig, top=0.92, bottom=0.05, left=0.06, hspace=0.55)
    _save(fig, path, DIAGNOSTIC_DPI)


def se_force_length(animal, table: pd.DataFrame, hill, comp_hill, path) -> None:
    """Fig 5.8: uncompensated (x) and SE-compensated (+) force-length points with both model curves."""
    fig, ax = plt.subplots(figsize=(6, 4.2))
    L = np.linspace(1.0, 2.0, 300)
    c0, c1 = hill.curves(), comp_hill.curves()
    for k, (act, d) in enumerate(table.groupby("activation", sort=True)):
        shade = str(0.0 + 0.45 * k)
        ax.plot(d["length_mm"], d["active_force_mN"], "x", color=shade, ms=7)
        ax.plot(d["compensated_length_mm"], d["active_force_mN"], "+", color=shade, ms=9)
        ax.plot(L, c0.isometric_active_force(L, float(act)), "-", color=shade, lw=1,
                label=f"act {act:g}: uncompensated (curv_hyp {hill.curv_hyp:.3g})")
        ax.plot(L, c1.isometric_active_force(L, float(act)), "--", color=shade, lw=1,
                label=f"act {act:g}: SE-compensated (curv_hyp {comp_hill.curv_hyp:.3g})")
        for _, r in d.iterrows():
            ax.annotate("", (r["compensated_length_mm"], r["active_force_mN"]), (r["length_mm"], r["active_force_mN"]),
                        arrowprops=dict(arrowstyle="-", color=shade, lw=0.5))
    ax.set_xlabel("length (mm)  [x: whole muscle, +: contractile element]")
    ax.set_ylabel("active force (mN)")
    ax.set_title(f"Muscle {animal}: SE compensation of the force-length curve")
    ax.legend(fontsize=7)
    _layout(fig, top=0.92, bottom=0.12, left=0.12)
    _save(fig, path)


def _pick(traces: pd.DataFrame, paradigm: str, label: str | None = None) -> list[pd.DataFrame]:
    d = traces[traces["paradigm"] == paradigm]
    if label is not None:
        d = d[d["label"] == label]
    return [g for _, g in d.groupby("trial_id", sort=False)]


def se_simulations(animal, traces: pd.DataFrame, path) -> None:
    """Fig 5.9: uncompensated (dark) vs SE-compensated (light) simulations, recordings gray."""
    fixed = _pick(traces, "IM_fixed")
    panels = [("a) IM_fixed", fixed), ("b) IM_phys pattern 2", _pick(traces, "IM_phys", "pattern 2")),
              ("c) IT_phys pattern 2", _pick(traces, "IT_phys", "pattern 2"))]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for ax, (title, groups) in zip(axes, panels):
        for g in groups:
            ax.plot(g["t_s"], g["recorded"], color="0.75", lw=1.2)
            ax.plot(g["t_s"], g["muscle_specific"], color="k", lw=0.9)
            ax.plot(g["t_s"], g["se_compensated"], color="tab:orange", lw=0.9)
        ax.set_title(title, fontsize=9)
        if groups:
            ax.set_ylabel(_ylabel(groups[0]["channel"].iloc[0]))
        ax.set_xlabel("time (s)")
    axes[0].plot([], [], color="0.75", label="recorded")
    axes[0].plot([], [], color="k", label="uncompensated")
    axes[0].plot([], [], color="tab:orange", label="SE-compensated")
    axes[0].legend(fontsize=7)
    fig.suptitle(f"Muscle {animal}: simulations with and without SE-compensated force-length curve")
    _layout(fig, top=0.85, bottom=0.14, left=0.06)
    _save(fig, path)


def se_errors(animal, err: pd.DataFrame, path) -> None:
    """Fig 5.10: NRMSD per simulation condition, uncompensated vs SE-compensated."""
    d = err[err["configuration"].isin(["muscle_specific", "se_compensated"])]
    piv = d.pivot_table(index=["paradigm", "label", "trial_id"], columns="configuration", values="nrmsd_pct")
    order = {"IM_fixed": 0, "IM_phys": 1, "IT_phys": 2}
    piv = piv.reset_index()
    piv["o"] = piv["paradigm"].map(order)
    piv["f"] = piv["label"].str.extract(r"(\d+)")[0].astype(float)
    piv = piv.sort_values(["o", "f", "trial_id"])
    x = np.arange(len(piv))
    fig, ax = plt.subplots(figsize=(max(6, 0.7 * len(piv)), 3.6))
    ax.bar(x - 0.2, piv["muscle_specific"], 0.4, color="k", label="uncompensated")
    ax.bar(x + 0.2, piv["se_compensated"], 0.4, color="tab:orange", label="SE-compensated")
    short = {"IM_fixed": "IM", "IM_phys": "IM", "IT_phys": "IT"}
    ax.set_xticks(x, [f"{short[p]} {lab}" for p, lab in zip(piv["paradigm"], piv["label"])], rotation=45, ha="right",
                  fontsize=8)
    ax.set_ylabel("NRMSD (%)")
    ax.set_title(f"Muscle {animal}: error with and without SE compensation")
    ax.legend(fontsize=8)
    _layout(fig, top=0.9, bottom=0.3, left=0.1)
    _save(fig, path)


def fig_5_3(act: pd.DataFrame, path) -> None:
    """Fig 5.3: optimal time constant (filter) and scaling per fixed frequency, one line per muscle."""
    d = act[act["paradigm"] == "IM_fixed"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for animal, g in d.groupby("animal", sort=True):
        g = g.groupby("frequency_hz", as_index=False).agg(tau_s=("tau_s", "mean"), scaling=("scaling", "mean"))
        axes[0].plot(g["frequency_hz"], 1e3 * g["tau_s"], "o-", lw=1, ms=4, label=animal)
        axes[1].plot(g["frequency_hz"], g["scaling"], "o-", lw=1, ms=4, label=animal)
    axes[0].set_ylabel("time constant tau (ms)  [filter = exp(-dt / tau)]")
    axes[1].set_ylabel("scaling")
    for ax, t in zip(axes, ("a) time constant (thesis: filter)", "b) scaling")):
        ax.set_xlabel("stimulation frequency (Hz)")
        ax.set_title(t)
    axes[1].legend(fontsize=7, ncol=2)
    _layout(fig, top=0.92, bottom=0.13, left=0.08)
    _save(fig, path)


def fig_5_4(act: pd.DataFrame, par: pd.DataFrame, path) -> None:
    """Fig 5.4: per-muscle activation parameters of each paradigm (mean +- SD), lines through the means."""
    animals = sorted(act["animal"].unique())
    x = np.arange(len(animals))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for qi, (ax, q) in enumerate(zip(axes, ("tau", "scaling"))):
        for k, p in enumerate(("IM_fixed", "IM_phys", "IT_phys")):
            marker, color = PARADIGM_STYLE[p]
            means, sds = [], []
            for a in animals:
                g = act[(act["animal"] == a) & (act["paradigm"] == p)]
                vals = 1e3 * g["tau_s"].to_numpy() if q == "tau" else g["scaling"].to_numpy()
                means.append(np.mean(vals) if vals.size else np.nan)
                sds.append(np.std(vals, ddof=1) if vals.size > 1 else np.nan)
            xo = x + (k - 1) * 0.12
            ax.errorbar(xo, means, yerr=sds, fmt=marker, color=color, ms=6, capsize=2, lw=0.8)
            pm = [par[(par["animal"] == a) & (par["paradigm"] == p)] for a in animals]
            line = [float(r["tau_s"].iloc[0] * 1e3 if q == "tau" else r["scaling"].iloc[0]) if len(r) else np.nan
                    for r in pm]
            ax.plot(xo, line, "-", color=color, lw=1, label=p)
        im = [par[(par["animal"] == a) & (par["paradigm"] == "IM_all")] for a in animals]
        ax.plot(x, [float(r["tau_s"].iloc[0] * 1e3 if q == "tau" else r["scaling"].iloc[0]) if len(r) else np.nan
                    for r in im], "-", color="tab:blue", alpha=0.35, lw=5, label="IM_all")
        ax.set_xticks(x, animals)
        ax.set_xlabel("muscle")
        ax.set_ylabel("time constant tau (ms)" if q == "tau" else "scaling")
        ax.set_title("a) time constant (thesis: filter)" if qi == 0 else "b) scaling")
    axes[0].legend(fontsize=7)
    _layout(fig, top=0.92, bottom=0.13, left=0.07)
    _save(fig, path)


def fig_5_5(traces: pd.DataFrame, err: pd.DataFrame, animal: str, pattern: str, path) -> None:
    """Fig 5.5: the mean-performance muscle, IM_fixed 40-100 Hz, IM_phys and IT_phys pattern N."""
    fixed = _pick(traces, "IM_fixed")
    fig = plt.figure(figsize=(12, 6.5))
    gs = fig.add_gridspec(2, max(len(fixed), 2))
    e = err[(err["configuration"] == "muscle_specific") & (err["animal"] == animal)].set_index("trial_id")["nrmsd_pct"]
    for k, g in enumerate(fixed):
        ax = fig.add_subplot(gs[0, k])
        ax.plot(g["t_s"], g["recorded"], **REC)
        ax.plot(g["t_s"], g["muscle_specific"], **SIM)
        ax.set_title(f"a) IM_fixed {g['label'].iloc[0]}: {e.get(g['trial_id'].iloc[0], np.nan):.1f} %", fontsize=8)
        ax.set_xlabel("time (s)", fontsize=8)
        if k == 0:
            ax.set_ylabel("force (mN)")
    half = max(len(fixed), 2) // 2
    for j, (par, lab) in enumerate((("IM_phys", "b"), ("IT_phys", "c"))):
        ax = fig.add_subplot(gs[1, j * half:(j + 1) * half])
        for g in _pick(traces, par, f"pattern {pattern}"):
            ax.plot(g["t_s"], g["recorded"], **REC)
            ax.plot(g["t_s"], g["muscle_specific"], **SIM)
            ax.set_title(f"{lab}) {par} pattern {pattern}: {e.get(g['trial_id'].iloc[0], np.nan):.1f} %", fontsize=9)
            ax.set_ylabel(_ylabel(g["channel"].iloc[0]))
        ax.set_xlabel("time (s)")
    fig.suptitle(f"Muscle {animal} (overall error closest to the mean of all muscles): recorded gray, simulated black")
    _layout(fig, top=0.92, bottom=0.08, left=0.06, hspace=0.35)
    _save(fig, path)


def fig_5_6(conf: pd.DataFrame, path) -> None:
    """Fig 5.6: NRMSD of the four configurations (overall, IM, IT) with the thesis's overall values."""
    c = conf.set_index("configuration").reindex(list(CONFIGURATIONS))
    groups = ("overall_pct", "IM_pct", "IT_pct")
    x = np.arange(len(groups))
    w = 0.2
    fig, ax = plt.subplots(figsize=(8, 4))
    shades = ("0.1", "0.4", "0.6", "0.8")
    for k, name in enumerate(CONFIGURATIONS):
        vals = [c.loc[name, g] for g in groups]
        ax.bar(x + (k - 1.5) * w, vals, w, color=shades[k], edgecolor="k", label=LABELS[name])
        th = c.loc[name, "thesis_overall_pct"]
        if np.isfinite(th):
            ax.plot([x[0] + (k - 1.5) * w], [th], "r_", ms=14, mew=2)
    ax.plot([], [], "r_", ms=14, mew=2, label="thesis (overall)")
    ax.set_xticks(x, ["overall", "isometric", "isotonic"])
    ax.set_ylabel("NRMSD (%)")
    ax.set_title("Error of the four model configurations")
    ax.legend(fontsize=8)
    _layout(fig, top=0.92, bottom=0.08, left=0.09)
    _save(fig, path)


def fig_5_7(err: pd.DataFrame, traces_paths: dict[str, str], pattern: str, path) -> None:
    """Fig 5.7: IM_phys pattern N, best / mean / worst muscle per configuration."""
    sel = err[(err["paradigm"] == "IM_phys") & (err["label"] == f"pattern {pattern}")]
    cache: dict[str, pd.DataFrame] = {}
    fig, axes = plt.subplots(3, 4, figsize=(14, 8), sharex=True)
    for j, name in enumerate(CONFIGURATIONS):
        d = sel[sel["configuration"] == name].sort_values(["nrmsd_pct", "animal"])
        if d.empty:
            continue
        mean = d["nrmsd_pct"].mean()
        picks = [d.iloc[0], d.iloc[int(np.argmin(np.abs(d["nrmsd_pct"].to_numpy() - mean)))], d.iloc[-1]]
        for i, (row, what) in enumerate(zip(picks, ("best", "mean", "worst"))):
            a = row["animal"]
            if a not in cache:
                cache[a] = pd.read_csv(traces_paths[a], sep="\t")
            g = cache[a][cache[a]["trial_id"] == row["trial_id"]]
            ax = axes[i, j]
            ax.plot(g["t_s"], g["recorded"], **REC)
            ax.plot(g["t_s"], g[name], **SIM)
            ax.text(0.97, 0.93, f"{a}: {row['nrmsd_pct']:.1f} %", transform=ax.transAxes, ha="right", va="top", fontsize=8)
            if i == 0:
                ax.set_title(LABELS[name], fontsize=9)
            if j == 0:
                ax.set_ylabel(f"{what}\nforce (mN)")
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(f"IM_phys pattern {pattern}: best, mean and worst muscle per configuration")
    _layout(fig, top=0.93, bottom=0.07, left=0.07, hspace=0.15)
    _save(fig, path)
