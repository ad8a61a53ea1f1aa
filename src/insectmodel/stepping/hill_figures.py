"""Figures of the muscle-driven stepping (issue 15): Fig 2.2-style kinematics and period / robustness."""

from __future__ import annotations

import numpy as np
import pandas as pd

from insectmodel.stepping.figures import save_png, plt

CONF_LABEL = {"muscle_specific": "muscle specific", "fmax_averaged": "Fmax averaged",
              "fmax_specific": "Fmax specific", "all_averaged": "all averaged"}


def kinematics_figure(hill: pd.DataFrame, linear: pd.DataFrame, animal: str, condition: str, t0: float, t1: float):
    """Fig 2.2 style (middle leg sideways): extensor command, activation, force, FT / CT angle, tarsus,
    ground contact; the Hill-extensor run (black) over the linear-muscle run (grey)."""
    h = hill[(hill["condition"] == condition) & hill["time_s"].between(t0, t1)]
    lin = linear[(linear["condition"] == condition) & linear["time_s"].between(t0, t1)]
    rows = [
        ("ext_level", "extensor level\n(Table 2.5)", "act_ext"),
        ("ext_rate_hz", "spike rate\n(Hz)", None),
        ("ext_activation", "activation\n(ch. 5)", None),
        ("ext_force_mN", "extensor\nforce (mN)", "ext_force_mN"),
        ("gamma_deg", "FT angle γ\n(deg)", "gamma_deg"),
        ("beta_deg", "CT angle β\n(deg)", "beta_deg"),
        ("tarsus_y_mm", "tarsus y\n(mm)", "tarsus_y_mm"),
        ("tarsus_z_mm", "tarsus z\n(mm)", "tarsus_z_mm"),
        ("ground_contact", "ground\ncontact", "ground_contact"),
    ]
    fig, axes = plt.subplots(len(rows), 1, figsize=(7.0, 1.05 * len(rows) + 0.8), sharex=True)
    for ax, (col, label, lcol) in zip(axes, rows):
        if lcol is not None and lcol in lin:
            ax.plot(lin["time_s"], lin[lcol], color="0.65", lw=1.0, label="linear muscle (ch. 2)")
        ax.plot(h["time_s"], h[col], color="k", lw=1.0, label=f"fitted extensor of {animal}")
        ax.set_ylabel(label, fontsize=7)
        ax.tick_params(labelsize=7)
    axes[0].legend(fontsize=6, loc="upper right", ncol=2, frameon=False)
    axes[-1].set_xlabel("time (s)", fontsize=8)
    fig.suptitle(f"Middle leg, {condition.split('_')[1]} stepping: fitted Hill extensor of {animal} vs the linear muscle",
                 fontsize=9)
    fig.tight_layout()
    return fig


def period_robustness_figure(main: pd.DataFrame, tol: pd.DataFrame):
    """a, b: period per animal and configuration (both conditions), linear muscle as a line;
    c, d: fraction of stable noisy runs per animal (angle / activation noise), linear as a line."""
    conds = [c for c in ("middle_sideways", "middle_forward") if c in set(main["condition"])]
    fig, axes = plt.subplots(2, 2, figsize=(9.0, 6.0))
    animals = sorted(a for a in main["animal"].unique() if a not in ("linear", "population"))
    x = {a: i for i, a in enumerate(animals)}
    for ax, cond in zip(axes[0], conds):
        m = main[main["condition"] == cond]
        for k, (conf, g) in enumerate(m[m["configuration"] != "linear"].groupby("configuration", sort=True)):
            if conf == "all_averaged":
                ax.axhline(float(g["period_mean_s"].iloc[0]), color="tab:purple", ls=":", lw=1, label="all averaged")
                continue
            g = g[g["animal"].isin(x)]
            ok = g["stable"].astype(bool)
            xs = np.array([x[a] for a in g["animal"]]) + (k - 1) * 0.15
            ax.scatter(xs[ok], g["period_mean_s"][ok], s=18, label=CONF_LABEL.get(conf, conf))
            ax.scatter(xs[~ok], g["period_mean_s"][~ok], s=18, marker="x", color="r")
        lin = m[m["configuration"] == "linear"]
        if not lin.empty:
            ax.axhline(float(lin["period_mean_s"].iloc[0]), color="0.4", lw=1.2, label="linear muscle")
        ax.set_xticks(range(len(animals)), animals)
        ax.set_ylabel("step period (s)")
        ax.set_title(f"{cond.replace('_', ' ')} (x: not stable)", fontsize=9)
        ax.legend(fontsize=6, frameon=False)
    for ax, noise in zip(axes[1], ("angle", "activation")):
        t = tol[tol["noise"] == noise]
        ind = t[t["animal"].isin(x)]
        ax.bar([x[a] for a in ind["animal"]], ind["stable_fraction"], color="tab:blue", alpha=0.7,
               label="fitted extensor (stable fraction of runs)")
        lin = t[t["animal"] == "linear"]
        if not lin.empty:
            ax.axhline(float(lin["stable_fraction"].iloc[0]), color="0.3", lw=1.2, label="linear muscle")
        for a, row in ind.set_index("animal").iterrows():
            ax.text(x[a], 0.02, f"{row['tolerated_level']:g}", ha="center", fontsize=6, color="w")
        ax.set_ylim(0, 1.05)
        ax.set_xticks(range(len(animals)), animals)
        ax.set_ylabel("stable runs (fraction)")
        lv = f"tolerated level of linear: {float(lin['tolerated_level'].iloc[0]):g}" if not lin.empty else ""
        ax.set_title(f"{noise} noise (numbers: tolerated level) {lv}", fontsize=8)
        ax.legend(fontsize=6, frameon=False, loc="lower right")
    fig.tight_layout()
    return fig


def write_figures(config: dict, main: pd.DataFrame, tol: pd.DataFrame, trajectories: dict, linear_traj: str,
                  out_kinematics: str, out_period: str):
    from insectmodel.stepping.hill_pipeline import read_tsv

    hs = config["hill_stepping"]
    animal = hs.get("figure_animal")
    if animal not in trajectories:
        animal = sorted(trajectories)[0]
    t0, t1 = (float(v) for v in hs["figure_window_s"])
    fig = kinematics_figure(read_tsv(trajectories[animal]), read_tsv(linear_traj), animal, "middle_sideways", t0, t1)
    save_png(fig, out_kinematics)
    save_png(period_robustness_figure(main, tol), out_period)
