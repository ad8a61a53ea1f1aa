"""Step-cycle analysis of a run: cycle detection, period, CV, sequence conformity, state tables.

A memoryless, level-triggered controller in continuous time switches back and forth at a
threshold that the motion keeps touching (a *sliding mode*): e.g. at the AR angle during late
stance RDF and RDE alternate every few control updates, the FT muscles alternating and the FT
joint held at the threshold; at touch-down and lift-off ground contact flickers.  The phases of
the thesis's tables are therefore read from *macro states*: a visit shorter than
``sliding_max_dwell_s`` that is part of an alternation between two states differing only in
their FT letter (F/E) is a sliding-mode visit; the whole alternation is one macro visit, labelled
with the extension variant (the sliding mode exists because GC and not-AR keep re-triggering
extension).  Long visits keep their own state.  Both the macro and the raw (strict) sequences are
reported.

A cycle starts at each entry into the first state of the condition's normal sequence (the swing
state numbered 1 in Tables 2.6, 2.8, 2.10, 2.12) and ends at the next such entry.  A cycle
*conforms* when its macro-state sequence is exactly the normal sequence (``strict``: its raw
sequence).  The period CV is std/mean of the complete cycles' periods (ddof=1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from insectmodel.stepping.controller import SIGNAL_LABELS, normal_sequence, transition_table


@dataclass(frozen=True)
class Cycles:
    starts: np.ndarray  # s, entry times into the swing state
    periods: np.ndarray  # s
    sequences: list[tuple[str, ...]]
    conforming: np.ndarray  # bool per cycle

    @property
    def n(self) -> int:
        return len(self.periods)


DEFAULT_SLIDING_MAX_DWELL_S = 0.01


def _pair_key(state: str) -> tuple[str, int] | None:
    """States that differ only in the FT letter share a key (FT letter is first in sideways states)."""
    i = 0 if len(state) == 2 else 2
    if state[i] not in "FE":
        return None
    return (state[:i] + "_" + state[i + 1:], i)


def _extension_variant(state: str) -> str:
    i = 0 if len(state) == 2 else 2
    return state[:i] + "E" + state[i + 1:]


def macro_visits(transitions: pd.DataFrame, sliding_max_dwell_s: float = DEFAULT_SLIDING_MAX_DWELL_S):
    """[(state, t_enter)] with sliding-mode alternations merged (see module docstring)."""
    tr = transitions.sort_values("time_s", kind="stable")
    states = tr["to_state"].to_list()
    times = tr["time_s"].to_numpy(float)
    n = len(states)
    if n == 0:
        return []
    dwell = np.append(np.diff(times), np.inf)
    labels = list(states)
    for i in range(n):
        if dwell[i] >= sliding_max_dwell_s:
            continue
        key = _pair_key(states[i])
        if key is None:
            continue
        nb = [j for j in (i - 1, i + 1) if 0 <= j < n]
        if any(_pair_key(states[j]) == key and states[j] != states[i] for j in nb):
            labels[i] = _extension_variant(states[i])
    out = []
    for lab, t in zip(labels, times):
        if not out or out[-1][0] != lab:
            out.append((lab, float(t)))
    return out


def cycles(transitions: pd.DataFrame, condition: str, strict: bool = False,
           sliding_max_dwell_s: float = DEFAULT_SLIDING_MAX_DWELL_S, start_s: float = 0.0) -> Cycles:
    """Cycles from the transition list of a run (columns time_s, from_state, to_state).

    Only cycles that start at or after ``start_s`` (the start-up transient) are counted.
    """
    seq = tuple(normal_sequence(condition))
    if strict:
        tr = transitions.sort_values("time_s", kind="stable")
        visits = list(zip(tr["to_state"].to_list(), tr["time_s"].to_numpy(float)))
    else:
        visits = macro_visits(transitions, sliding_max_dwell_s)
    starts = [i for i, (st, t) in enumerate(visits) if st == seq[0] and t >= start_s]
    times = np.array([visits[i][1] for i in starts], float)
    seqs = [tuple(v[0] for v in visits[a:b]) for a, b in zip(starts[:-1], starts[1:])]
    conf = np.array([s_ == seq for s_ in seqs], bool)
    return Cycles(times, np.diff(times), seqs, conf)


def coordinated(sequence, normal) -> bool:
    """A cycle keeps the thesis's inter-joint coordination (section 2.4.3.1) when it visits only states of
    the normal loop and enters them first in the normal order; returns to an earlier stance state (a
    touch-down bounce, an RDF/RDE re-entry) are allowed.  A premature swing (EL -> FL), the dashed paths
    (RLF) or a lost phase are not."""
    normal = tuple(normal)
    if any(st not in normal for st in sequence):
        return False
    first = tuple(dict.fromkeys(sequence))
    return first == normal


def stance_states(condition: str) -> frozenset[str]:
    """The states in which the stepping leg is in stance (ground contact to lift-off).

    Three-joint conditions: every retraction state, as the TC rule of Tables 2.9/2.11 ("RET: GC, PRO:
    not GC") switches retraction on at ground contact and off at its loss.  Sideways (TC held, Table 2.4 a):
    FD, entered at ground contact (ED -> FD) and left when not-AR ends the stance (FD -> EL); the lift-off
    after it (the levator's few ms, docs/stepping.md) is not counted.
    """
    if condition == "middle_sideways":
        return frozenset({"FD"})
    return frozenset(s for s in transition_table(condition)["states"] if s.startswith("R"))


def stance_fraction(transitions: pd.DataFrame, condition: str, duration_s: float, start_s: float = 0.0) -> float:
    """Fraction of [start_s, duration_s] the controller spends in :func:`stance_states` (from the transitions)."""
    if not duration_s > start_s:
        raise ValueError(f"stance_fraction: duration_s ({duration_s}) must exceed start_s ({start_s})")
    tr = transitions.sort_values("time_s", kind="stable")
    times = np.concatenate([[0.0], tr["time_s"].to_numpy(float), [float(duration_s)]])
    states = [normal_sequence(condition)[0]] + tr["to_state"].to_list()
    stance = stance_states(condition)
    t0, t1 = np.clip(times[:-1], start_s, duration_s), np.clip(times[1:], start_s, duration_s)
    inside = sum(b - a for a, b, st in zip(t0, t1, states) if st in stance)
    return float(inside / (duration_s - start_s))


def summary(transitions: pd.DataFrame, condition: str, duration_s: float,
            sliding_max_dwell_s: float = DEFAULT_SLIDING_MAX_DWELL_S, start_s: float = 0.0) -> dict:
    """Stepping summary: cycles, mean period, period CV, conformity fraction (macro and strict)."""
    c = cycles(transitions, condition, sliding_max_dwell_s=sliding_max_dwell_s, start_s=start_s)
    strict = cycles(transitions, condition, strict=True, start_s=start_s)
    per = c.periods
    mean = float(per.mean()) if c.n else float("nan")
    cv = float(per.std(ddof=1) / mean) if c.n > 1 else float("nan")
    return {
        "condition": condition,
        "duration_s": float(duration_s),
        "cycles": int(c.n),
        "period_mean_s": mean,
        "period_sd_s": float(per.std(ddof=1)) if c.n > 1 else float("nan"),
        "period_cv": cv,
        "conforming_cycles": int(c.conforming.sum()),
        "conformity": float(c.conforming.mean()) if c.n else 0.0,
        "coordination": float(np.mean([coordinated(q, normal_sequence(condition)) for q in c.sequences])) if c.n else 0.0,
        "strict_cycles": int(strict.n),
        "strict_conformity": float(strict.conforming.mean()) if strict.n else 0.0,
        "stance_fraction": stance_fraction(transitions, condition, duration_s, start_s),
        "transitions": int(len(transitions)),
        "normal_sequence": "-".join(normal_sequence(condition)),
        "analysis_start_s": float(start_s),
    }


def meets_criteria(s: dict, min_cycles: int, max_cv: float, min_conformity: float) -> bool:
    """Issue-6 stepping criteria on a summary dict."""
    return bool(s["cycles"] >= min_cycles and s["period_cv"] < max_cv and s["conformity"] >= min_conformity)


def state_sequence_table(transitions: pd.DataFrame, condition: str) -> pd.DataFrame:
    """Tables 2.6/2.8/2.10/2.12 regenerated from the transitions that occurred.

    One row per (from state, signal) cell that fired: the state entered, how often, the printed
    Table 2.4 entry for that cell, and the state numbers of the normal control loop (1 = swing
    start, as in the thesis tables; 0 = not in the loop).
    """
    seq = normal_sequence(condition)
    number = {s: i + 1 for i, s in enumerate(seq)}
    printed = transition_table(condition, corrected=False)["rows"]
    used = transition_table(condition, corrected=True)["rows"]
    c = cycles(transitions, condition)
    g = (
        transitions.groupby(["from_state", "signal", "to_state"], sort=True)
        .size()
        .rename("count")
        .reset_index()
    )
    g["signal_label"] = g["signal"].map(SIGNAL_LABELS)
    g["from_number"] = g["from_state"].map(number).fillna(0).astype(int)
    g["to_number"] = g["to_state"].map(number).fillna(0).astype(int)
    g["table_2_4_printed"] = [printed[s][f] for f, s in zip(g["from_state"], g["signal"])]
    g["table_2_4_used"] = [used[s][f] for f, s in zip(g["from_state"], g["signal"])]
    nxt = {seq[i]: seq[(i + 1) % len(seq)] for i in range(len(seq))}
    g["normal_loop_step"] = [nxt.get(f) == t for f, t in zip(g["from_state"], g["to_state"])]
    g["fraction_of_from_state"] = g["count"] / g.groupby("from_state")["count"].transform("sum")
    g.attrs["cycles"] = c.n
    cols = ["from_number", "from_state", "signal", "signal_label", "to_state", "to_number", "count",
            "fraction_of_from_state", "normal_loop_step", "table_2_4_printed", "table_2_4_used"]
    return g[cols].sort_values(["from_number", "from_state", "count", "signal"], ascending=[True, True, False, True],
                               kind="stable").reset_index(drop=True)
