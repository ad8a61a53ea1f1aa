"""The one registry of every table and figure of the thesis, and where the pipeline regenerates it.

Each :class:`Item` names a thesis table or figure (or a published result without a number, such as the
R² summaries of chapter 3), the workflow output that regenerates it (paths relative to the results
folder, following ``figures/fig_<ch>_<n>.png`` and ``tables/table_<ch>_<n>.tsv``), the reference-data
item it is compared with, and, for an item that is not regenerated, the reason.

An item counts as *regenerated* when a rule of the workflow produces its first output
(:func:`producible`).  Registering a new stage's output is therefore a one-line change here: put the
path on the item.  Items drawn by :mod:`insectmodel.report.schematics` carry ``schematic=True``.

Per-animal outputs are listed in :data:`ANIMAL_SECTIONS` (folders under the results folder, with
``{animal}`` in them); the animal pages show every table and figure found there.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Iterable

CHAPTERS = {
    2: "Simulation of insect walking",
    3: "Muscle modeling of the extensor tibiae",
    4: "Inter-animal variation and parameter correlations",
    5: "Simulating and comparing individual Hill-type models",
}

# The stage (issue) expected to produce an item; used in the reason of a missing item.
STAGES = {
    "stepping": "chapter 2 stepping simulation (workflow/rules/stepping.smk)",
    "fits": "chapter 3-4 extraction and fits",
    "virtual_lab": "virtual lab",
    "simulation": "chapter 5 muscle simulation",
    "report": "report (insectmodel.report.schematics)",
    "hill_stepping": "muscle-driven stepping (workflow/rules/hill_stepping.smk, issue 15)",
}


EVIDENCE: dict[str, str] = {
    "independent": "independent evidence: nothing in the pipeline or the virtual lab was set from, tuned to or "
                   "read back as this value",
    "read-back": "read-back: the value is an input of the model and is printed from it",
    "calibration": "calibration target: the virtual lab's noise or phenomena were sized to reproduce it",
    "tuning": "tuning target: the model's parameters were tuned until it matched",
    "input-recovery": "input recovery: the virtual lab's animals were generated from Table 4.1, so agreement shows "
                      "that the thesis's procedures return their own inputs (a check of the method, not of the "
                      "thesis's muscles); the passive k1, k2 were generated from Table 4.1's curves with the "
                      "read-out scatter removed, their spread (the k1 fold) sized with the passive R^2 as a "
                      "calibration target (generator 1.4, docs/virtual-lab.md)",
    "derivation": "derivation: an arithmetic consequence of other printed numbers (checks the reading of the text)",
}
EVIDENCE_OF: dict[str, str] = {
    # chapter 2: Table 2.1 is the model's body read back; Tables 2.6-2.12 were the stepping model's tuning target
    "table_2_1": "read-back", "table_2_5": "read-back", "table_2_7": "read-back", "table_2_9": "read-back",
    "table_2_11": "read-back", "table_2_4": "read-back",
    **{f"table_2_{n}": "tuning" for n in (6, 8, 10, 12)},
    # chapter 3: the R^2 are the virtual lab's calibration targets (docs/virtual-lab.md)
    "r2_summary_chapter_3": "calibration", "r2_fig_3_12": "calibration",
    # chapter 4: everything derived from the recovered Table 4.1 inherits it from the generator's input
    "table_4_1": "input-recovery", "chapter_4_ranges": "input-recovery", "spearman_chapter_4": "input-recovery",
    "weak_correlations_4_4_1": "input-recovery",
    "spearman_alpha": "derivation",
    # issue 13: Fig 4.7's power law is fitted to the recovered Table 4.1 (generated from the printed one)
    "power_law_fig_4_7": "input-recovery",
}

CHAPTER_4_RANGE_QUANTITIES = tuple(
    f"{name}.{part}" for name, parts in (
        ("passive_force_mN_at_1_2_mm", ("range.0", "range.1")), ("passive_force_mN_at_1_6_mm", ("range.0", "range.1")),
        ("passive_fold_at_1_2_mm", ("value",)), ("passive_fold_at_1_6_mm", ("value",)),
        ("series_elastic_length_at_200_mN_mm", ("value",)),
        ("half_max_activation", ("range.0", "range.1")), ("force_at_activation_0_2_mN", ("range.0", "range.1")),
        ("k3_N_mm2", ("range.0", "range.1", "fold")), ("A", ("range.0", "range.1", "fold")),
        ("B", ("range.0", "range.1", "fold")), ("Fmax_mN", ("range.0", "range.1", "fold")),
        ("curv_hyp", ("range.0", "range.1", "fold")), ("vmax_inf_mm_s", ("range.0", "range.1")),
        ("force_length_fig_4_4a1", ("max_normalised_force.0", "max_normalised_force.1",
                                    "peak_length_mm.0", "peak_length_mm.1")),
        ("vmax_at_activation_1_mm_s", ("range.0", "range.1"))) for part in parts)


@dataclass(frozen=True)
class Keyed:
    """How a long regenerated table meets named published scalars (``compare="keyed"``): each row's
    ``value_column`` is compared with the reference field that ``ref_fields`` names for its ``key_column``."""

    key_column: str
    value_column: str
    label_columns: tuple[str, ...]
    ref_fields: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class Item:
    """One thesis table or figure (or numbered-less published result)."""

    key: str  # "fig_3_10", "table_4_1", "r2_summary_chapter_3"
    kind: str  # "figure" | "table" | "result"
    chapter: int
    number: str  # "3.10"; "" for results without a thesis number
    title: str
    section: str  # thesis section (and page where the thesis gives one)
    stage: str  # key of STAGES
    outputs: tuple[str, ...] = ()  # relative to the results folder; the first one is the item itself
    reference: str | None = None  # key in data/thesis_reference.yaml
    compare: str | None = None  # "table" | "pairs" | "keyed": how a table output meets the reference
    schematic: bool = False
    reason: str | None = None  # why it is not (or cannot be) regenerated; shown when no output exists
    short_label: str = ""  # for results without a thesis number
    keyed: Keyed | None = None  # for compare="keyed"

    @property
    def evidence(self) -> str:
        """What an agreement of this item with the thesis means (:data:`EVIDENCE`)."""
        return EVIDENCE_OF.get(self.key, "independent")

    @property
    def short(self) -> str:
        if self.number:
            return f"{'Fig' if self.kind == 'figure' else 'Table'} {self.number}"
        return self.short_label or self.key

    @property
    def label(self) -> str:
        if self.number:
            return f"{self.kind.capitalize()} {self.number}"
        return self.title

    @property
    def anchor(self) -> str:
        return f"item-{self.key}"

    @property
    def data_outputs(self) -> tuple[str, ...]:
        """Outputs that are tables (TSV), compared with the reference."""
        return tuple(o for o in self.outputs if o.endswith(".tsv"))

    @property
    def image_outputs(self) -> tuple[str, ...]:
        return tuple(o for o in self.outputs if o.endswith((".png", ".svg")))


def _fig(ch: int, n: int, title: str, section: str, stage: str, *, extra: Iterable[str] = (),
         reference: str | None = None, compare: str | None = None, schematic: bool = False,
         reason: str | None = None) -> Item:
    key = f"fig_{ch}_{n}"
    return Item(key, "figure", ch, f"{ch}.{n}", title, section, stage,
                (f"figures/{key}.png", *extra), reference, compare, schematic, reason)


def _tab(ch: int, n: int, title: str, section: str, stage: str, *, reference: str | None = None,
         compare: str | None = "table", reason: str | None = None) -> Item:
    key = f"table_{ch}_{n}"
    return Item(key, "table", ch, f"{ch}.{n}", title, section, stage, (f"tables/{key}.tsv",),
                reference, compare if reference else None, False, reason)


def _prescribed(what: str) -> str:
    return (f"a prescribed model input: the stepping controller (insectmodel.stepping.controller) reads {what} "
            "from thesis_reference.yaml, so the published values below are the values used; the "
            "transitions that actually occurred are regenerated as Tables 2.6, 2.8, 2.10 and 2.12")


_LITERATURE = ("a qualitative summary of the literature on sensory influences (section 2.3); no computation "
               "of the pipeline produces it - the controller it motivates is regenerated as Tables 2.4-2.12")
_GUSCHLBAUER = ("panel a of the thesis replots Fig. 9a of Guschlbauer et al. (2007), data that are not part of the "
                "recordings; the figure draws panel a from the example muscle's own per-level force-length points "
                "(eq 3.26 per level) and needs the stage's force-length derivation for all panels")

REGISTRY: tuple[Item, ...] = (
    # ---------------------------------------------------------------- chapter 2
    _fig(2, 1, "Key concepts of stick insect leg control (CPGs, motor systems, sense organs)", "2.1",
         "report", schematic=True),
    _tab(2, 1, "Size and mass of the body elements of the mechanical model", "2.2.2", "stepping",
         reference="table_2_1"),
    _tab(2, 2, "State transition matrix of middle leg control", "2.3", "stepping", reason=_LITERATURE),
    _tab(2, 3, "Summary of signals used for state transitions", "2.4", "stepping",
         reason="a verbal definition of the controller's input signals (section 2.4); shown as text in the "
                "thesis, the signals themselves are implemented in the stepping controller"),
    _tab(2, 4, "State transition tables of the stepping controller (a-d)", "2.4.1", "stepping",
         reference="table_2_4", reason=_prescribed("the transition tables (with the Table 2.4a corrections of "
                                                    "docs/errata.md)")),
    _tab(2, 5, "Muscle activation levels", "2.4.2", "stepping", reference="table_2_5",
         reason=_prescribed("the activation levels and magnitude functions")),
    _tab(2, 6, "Sequence of states and signals, middle leg sideways", "2.4.3.1", "stepping"),
    _tab(2, 7, "Transition rules and thresholds, middle leg (sideways, forward)", "2.4.3.1-2.4.3.2", "stepping",
         reference="table_2_7", reason=_prescribed("the thresholds")),
    _tab(2, 8, "Sequence of states and signals, middle leg forward", "2.4.3.2", "stepping"),
    _tab(2, 9, "Transition rules and thresholds, front leg", "2.4.4", "stepping", reference="table_2_9",
         reason=_prescribed("the thresholds")),
    _tab(2, 10, "Sequence of states and signals, front leg forward", "2.4.4", "stepping"),
    _tab(2, 11, "Transition rules and thresholds, hind leg", "2.4.4", "stepping", reference="table_2_11",
         reason=_prescribed("the thresholds (hind leg in the mirrored FT convention of docs/errata.md)")),
    _tab(2, 12, "Sequence of states and signals, hind leg forward", "2.4.4", "stepping"),
    _fig(2, 2, "Kinematics and muscle activations, middle leg sideways", "2.4.3.1", "stepping"),
    _fig(2, 3, "Kinematics and muscle activations, middle leg forward", "2.4.3.2", "stepping"),
    _fig(2, 4, "Kinematics and muscle activations, front leg forward", "2.4.4", "stepping"),
    _fig(2, 5, "Kinematics and muscle activations, hind leg forward", "2.4.4", "stepping"),
    Item("noise_tolerance", "result", 2, "", "Noise tolerance of stable stepping (joint angle and activation noise)",
         "2.4.3.1 (p. 18)", "stepping",
         ("tables/stepping_robustness_tolerance.tsv", "figures/stepping_robustness.png", "tables/stepping_robustness.tsv"),
         reference="noise_tolerance_chapter_2", compare="keyed", short_label="Noise tolerance",
         keyed=Keyed("noise", "tolerated_level", ("condition", "noise"),
                     (("angle", "joint_angle_rel"), ("activation", "muscle_activation_rel")))),
    # issue 15 (sections 2.5.3, 6.1): the fitted extensor of chapters 3-5 drives the chapter-2 leg
    Item("musclestep_summary", "result", 2, "", "Stepping driven by the fitted Hill-type extensor: cycles, period, "
         "CV, conformity, stance/swing, dt/2 convergence and activation timing per animal x configuration x condition",
         "2.5.3, 6.1", "hill_stepping",
         ("tables/hill_stepping_answers.tsv", "tables/hill_stepping_criteria.tsv", "tables/hill_stepping_timing.tsv",
          "tables/hill_stepping.tsv",
          "tables/hill_stepping_motor_rates.tsv"),
         short_label="Muscle-driven stepping"),
    Item("musclestep_kinematics", "result", 2, "", "Kinematics with one animal's fitted extensor (Fig 2.2 style, "
         "linear muscle in grey) and a video", "2.4.3.1, 2.5.3", "hill_stepping",
         ("figures/hill_stepping_kinematics.png", "figures/hill_stepping_video.mp4"),
         short_label="Muscle-driven kinematics"),
    Item("musclestep_robustness", "result", 2, "", "Step period and noise robustness (section 2.4.3.1) across "
         "animals and configurations, fitted extensor vs linear muscle", "2.4.3.1", "hill_stepping",
         ("figures/hill_stepping_period_robustness.png", "tables/hill_stepping_tolerance.tsv",
          "tables/hill_stepping_robustness.tsv"), short_label="Muscle-driven robustness"),
    # ---------------------------------------------------------------- chapter 3
    _fig(3, 1, "Muscle response to passive stretch", "3.2.4", "virtual_lab"),
    _fig(3, 2, "Time course of a quick-release experiment (series elasticity)", "3.2.4", "virtual_lab",
         extra=("figures/fig_3_2_schematic.png",)),
    _fig(3, 3, "Arrangement of the Hill-type model components (CE, PE, SE)", "3.3", "report", schematic=True),
    _fig(3, 4, "Exponential passive-force model and measured points", "3.3.1", "fits"),
    _fig(3, 5, "Scheme of the analytic derivation of k3 from quick releases", "3.3.2", "report", schematic=True),
    _fig(3, 6, "k3 from the linear fit of eq 3.9", "3.3.2", "fits"),
    _fig(3, 7, "Series elastic spring model", "3.3.2", "fits"),
    _fig(3, 8, "Force-activation measurement procedure", "3.3.3", "virtual_lab"),
    _fig(3, 9, "Force-activation model and data", "3.3.3", "fits"),
    _fig(3, 10, "Force-length measurement procedure", "3.3.4", "virtual_lab"),
    _fig(3, 11, "Scheme of the force-length model derivation (panel a: the example muscle's points, not "
         "Guschlbauer et al. 2007's)", "3.3.4", "fits", reason=_GUSCHLBAUER),
    _fig(3, 12, "Force-length curves of the example muscle", "3.3.4", "fits"),
    _fig(3, 13, "Time course of a quick release (force-velocity)", "3.3.5", "virtual_lab",
         extra=("figures/fig_3_13_schematic.png",)),
    _fig(3, 14, "vmax for different stimulation frequencies", "3.3.5", "fits"),
    _fig(3, 15, "vmax versus activation", "3.3.5", "fits"),
    _fig(3, 16, "Force-velocity curves of the model", "3.3.5", "fits"),
    Item("r2_summary_chapter_3", "result", 3, "", "Goodness of fit (R²) per curve type across animals",
         "3.3.1-3.3.5", "fits", ("tables/r2_summary_chapter_3.tsv",), reference="r2_summary_chapter_3",
         compare="table", short_label="R² summary"),
    # ---------------------------------------------------------------- chapter 4
    _tab(4, 1, "Individual Hill-type model parameters of the extensor muscles", "4.3 (p. 66)", "fits",
         reference="table_4_1"),
    _fig(4, 1, "Passive force curves of all muscles", "4.3.1", "fits"),
    _fig(4, 2, "Series elasticity models of all muscles", "4.3.2", "fits"),
    _fig(4, 3, "Force-activation curves, normalised and absolute", "4.3.3", "fits"),
    _fig(4, 4, "Force-length curves, normalised and absolute", "4.3.4", "fits"),
    _fig(4, 5, "vmax as a function of activation", "4.3.5", "fits"),
    _fig(4, 6, "Force-velocity curves, normalised and absolute", "4.3.5", "fits"),
    _fig(4, 7, "Correlation of k1 and k2 and the area argument", "4.3.6.1", "fits"),
    _fig(4, 8, "Interdependence of force-activation and force-length curves", "4.3.6.2", "fits"),
    _fig(4, 9, "Effect of A and B on the force difference", "4.3.6.2", "fits"),
    _fig(4, 10, "Effect of curv_hyp on the force difference", "4.3.6.2", "fits"),
    _fig(4, 11, "Correlations of A, B and curv_hyp", "4.3.6.2", "fits"),
    Item("spearman_chapter_4", "result", 4, "", "Spearman rank correlations of all 45 parameter pairs",
         "4.2.2, 4.3.6", "fits", ("tables/spearman_chapter_4.tsv",), reference="spearman_chapter_4",
         compare="pairs", short_label="Spearman pairs"),
    Item("chapter_4_ranges", "result", 4, "", "Ranges the text of 4.3.1-4.3.5 derives from Table 4.1",
         "4.3.1-4.3.5", "fits", ("tables/chapter_4_ranges.tsv",), reference="hill_curve_checks_chapter_4",
         compare="keyed", short_label="Chapter-4 ranges",
         keyed=Keyed("quantity", "value", ("quantity",), tuple((q, q) for q in CHAPTER_4_RANGE_QUANTITIES))),
    Item("weak_correlations_4_4_1", "result", 4, "", "Weak correlations of section 4.4.1 (R² of a linear fit)",
         "4.4.1", "fits", ("tables/weak_correlations_4_4_1.tsv",), reference="weak_correlations_4_4_1",
         compare="keyed", short_label="Weak correlations R²",
         keyed=Keyed("pair", "r2", ("pair",), (("A-B", "pairs.0.r2"), ("B-c_neg", "pairs.1.r2"),
                                               ("curv_hyp-c_neg", "pairs.2.r2")))),
    Item("r2_fig_3_12", "result", 3, "", "R² of the example muscle's per-level force-length fits (Fig 3.12a/b)",
         "3.3.4", "fits", ("tables/fig_3_12_r2.tsv",), reference="fig_3_12_r2", compare="keyed",
         short_label="Fig 3.12 R²", keyed=Keyed("panel", "r2", ("panel",), (("a", "a"), ("b", "b")))),
    Item("spearman_alpha", "result", 4, "", "Spearman alpha derived from the nominal 0.05 over the 45 pairs (Sidak)",
         "4.2.2", "fits", ("tables/spearman_alpha.tsv",), reference="spearman_chapter_4", compare="keyed",
         short_label="Spearman alpha", keyed=Keyed("quantity", "value", ("quantity",), (("alpha", "alpha"),))),
    # ---------------------------------------------------------------- chapter 5
    _tab(5, 1, "Simulation performance (NRMSD) of all muscles", "5.3.3", "simulation", reference="table_5_1"),
    _fig(5, 1, "Overview of the four model configurations", "5.2.1.4", "report", schematic=True),
    _fig(5, 2, "Building blocks of the simulations", "5.3.1", "report", schematic=True),
    _fig(5, 3, "Activation dynamics parameters over stimulation frequency", "5.3.2.1", "simulation"),
    _fig(5, 4, "Activation dynamics parameters of all muscles per paradigm", "5.3.2.2", "simulation"),
    _fig(5, 5, "Simulation results of the mean-performance muscle", "5.3.4", "simulation"),
    _fig(5, 6, "Error comparison of the four model configurations", "5.3.5", "simulation",
         extra=("tables/fig_5_6.tsv",), reference="fig_5_6", compare="table"),
    _fig(5, 7, "Best, mean and worst contractions per configuration", "5.3.6", "simulation"),
    _fig(5, 8, "Effect of SE compensation on the force-length curve", "5.4.4", "simulation"),
    _fig(5, 9, "Simulation results of the SE-compensated model", "5.4.4", "simulation"),
    _fig(5, 10, "Error of the SE-compensated versus the uncompensated model", "5.4.4", "simulation"),
    # issue 13: numbers printed in the text (insectmodel.simulation.printed, workflow/rules/printed_numbers.smk)
    Item("activation_ttests_5_3_2_2", "result", 5, "", "p values of the paired t-tests, isotonic vs isometric "
         "activation dynamics (ranges and means)", "5.3.2.2", "simulation", ("tables/activation_ttests_5_3_2_2.tsv",),
         reference="activation_ttests_5_3_2_2", compare="keyed", short_label="t-test p values",
         keyed=Keyed("quantity", "value", ("quantity",), tuple((q, q) for q in (
             "filter.p_min", "filter.p_max_others", "filter.p_max", "filter.p_max_muscle", "filter.p_mean",
             "scaling.p_min", "scaling.p_max", "scaling.p_mean", "scaling.p_above_0_005")))),
    Item("errors_fig_5_5", "result", 5, "", "Per-trace errors of Fig 5.5 (muscle H, physiological pattern 2) and "
         "the mean-performance muscle", "5.3.4", "simulation", ("tables/errors_fig_5_5.tsv",),
         reference="errors_fig_5_5", compare="keyed", short_label="Fig 5.5 errors",
         keyed=Keyed("quantity", "value", ("quantity",), tuple((q, q) for q in (
             "muscle", "IM_phys_pattern_2", "IT_phys_pattern_2")))),
    Item("groups_fig_5_6", "result", 5, "", "Fig 5.6 per group (overall, IM, IT): F_max-averaged excess and the "
         "averaged-Hill configurations", "5.3.5", "simulation", ("tables/groups_fig_5_6.tsv",),
         reference="groups_fig_5_6", compare="keyed", short_label="Fig 5.6 groups",
         keyed=Keyed("quantity", "value", ("quantity",), tuple((q, q) for q in (
             "fmax_averaged_minus_muscle_specific.overall", "fmax_averaged_minus_muscle_specific.IM",
             "fmax_averaged_minus_muscle_specific.IT", "fmax_specific.IM", "fmax_specific.IT", "all_averaged.IM",
             "all_averaged.IT")))),
    Item("configuration_improvement", "result", 5, "", "Error reduction of the muscle-specific configuration "
         "(about 40 % / almost 30 %)", "5.3.5, 5.4.5", "simulation", ("tables/configuration_improvement.tsv",),
         reference="configuration_improvement", compare="keyed", short_label="Improvement 40 %",
         keyed=Keyed("quantity", "value", ("quantity",), (("averaged_to_specific", "averaged_to_specific"),
                                                         ("fmax_averaged_to_specific", "fmax_averaged_to_specific")))),
    Item("deltas_fig_5_10", "result", 5, "", "Fig 5.10: error change by SE compensation per condition (muscle H)",
         "5.4.4", "simulation", ("tables/deltas_fig_5_10.tsv",), reference="deltas_fig_5_10", compare="keyed",
         short_label="Fig 5.10 deltas",
         keyed=Keyed("quantity", "value", ("quantity",), tuple((q, q) for q in (
             "largest_condition", "delta_40Hz", "others_max")))),
    Item("power_law_fig_4_7", "result", 4, "", "Fig 4.7a: k1 = a k2^b over the animals (only the sign of b is "
         "printed)", "4.3.6.1", "fits", ("tables/power_law_fig_4_7.tsv",), reference="power_law_fig_4_7",
         compare="keyed", short_label="Fig 4.7 power law",
         keyed=Keyed("quantity", "value", ("quantity",), (("exponent_sign", "exponent_sign"),))),
)

BY_KEY: dict[str, Item] = {it.key: it for it in REGISTRY}


@dataclass(frozen=True)
class AnimalSection:
    """A section of an animal page: every table and figure found in the folders listed."""

    key: str
    title: str
    stage: str  # key of STAGES
    folders: tuple[str, ...]  # relative to the results folder, with {animal}
    outputs: tuple[str, ...] = field(default=())  # files (with {animal}) a page waits for, when producible
    eligible: str = ""  # name of a workflow function listing the animals the stage runs for ("" = all valid)

    def folders_for(self, animal: str) -> list[str]:
        return [f.format(animal=animal) for f in self.folders]

    def outputs_for(self, animal: str) -> list[str]:
        return [o.format(animal=animal) for o in self.outputs]


ANIMAL_SECTIONS: tuple[AnimalSection, ...] = (
    AnimalSection("extraction", "Extraction diagnostics", "fits", ("extraction/{animal}",),
                  ("extraction/{animal}/points.tsv",)),
    # the thesis's procedure (parameters.tsv) and the corrected estimators of issue 13 (parameters_corrected.tsv,
    # corrections.tsv) side by side
    AnimalSection("fits", "Fits with R² and confidence intervals (thesis procedure and corrected estimators)", "fits",
                  ("fits/{animal}",), ("fits/{animal}/parameters.tsv", "fits/{animal}/quality.tsv",
                                       "fits/{animal}/parameters_corrected.tsv")),
    AnimalSection("kinetics", "Twitch and tetanus kinetics (interpolated and workloopR-compatible)", "fits",
                  ("kinetics/{animal}",), ("kinetics/{animal}/kinetics.tsv",)),
    AnimalSection("simulation", "Simulation traces against the recording", "simulation", ("simulation/{animal}",),
                  ("simulation/{animal}/nrmsd.tsv", "simulation/{animal}/traces.png"), eligible="simulation_animals"),
)


def item_of_output(rel_path: str) -> Item:
    """The registry item one output (relative to the results folder) belongs to."""
    for it in REGISTRY:
        if rel_path in it.outputs:
            return it
    raise KeyError(f"no registry item has the output {rel_path!r}")


def items_of_chapter(chapter: int) -> list[Item]:
    return [it for it in REGISTRY if it.chapter == chapter]


def producible(is_producer: Callable[[str], bool], results_prefix: str = "") -> set[str]:
    """Keys of the items whose first output some rule of the workflow produces.

    ``is_producer(path)`` answers whether a rule writes ``path`` (``results_prefix + output``).
    """
    prefix = results_prefix.rstrip("/") + "/" if results_prefix else ""
    return {it.key for it in REGISTRY if it.outputs and is_producer(prefix + it.outputs[0])}


def missing_reason(item: Item, has_producer: bool | None) -> str:
    """Why an item has no regenerated output (``has_producer`` None: the workflow was not asked)."""
    if item.reason and not has_producer:
        return f"not regenerated: {item.reason}"
    stage = STAGES.get(item.stage, item.stage)
    if has_producer is None:
        return f"no output found at results/{item.outputs[0]} (expected from the {stage})"
    if not has_producer:
        return f"not produced yet: no rule of the workflow writes results/{item.outputs[0]} (expected from the {stage})"
    return f"the rule for results/{item.outputs[0]} exists, but the file was not found when the report was built"


def validate_registry() -> None:
    """Check the registry is complete and consistent (raises ValueError)."""
    expected = ({f"table_2_{n}" for n in range(1, 13)} | {"table_4_1", "table_5_1"}
                | {f"fig_2_{n}" for n in range(1, 6)} | {f"fig_3_{n}" for n in range(1, 17)}
                | {f"fig_4_{n}" for n in range(1, 12)} | {f"fig_5_{n}" for n in range(1, 11)})
    keys = [it.key for it in REGISTRY]
    if len(keys) != len(set(keys)):
        raise ValueError("registry has duplicate keys")
    lacking = expected - set(keys)
    if lacking:
        raise ValueError(f"registry lacks thesis items: {sorted(lacking)}")
    for it in REGISTRY:
        if not it.outputs:
            raise ValueError(f"{it.key}: no output path")
        if it.compare and not it.reference:
            raise ValueError(f"{it.key}: compare={it.compare!r} without a reference item")
        if (it.compare == "keyed") != (it.keyed is not None):
            raise ValueError(f"{it.key}: compare='keyed' needs a Keyed spec (and only then)")
        if it.chapter not in CHAPTERS or it.stage not in STAGES:
            raise ValueError(f"{it.key}: unknown chapter or stage")


# ---- opt-in studies (not thesis items) ------------------------------------------------------------------------
# The population study of issue 17 (`snakemake population_study`; docs/population-study.md): shown in its own
# section of the index when its pooled outputs exist (paths relative to the results folder).
POPULATION_STUDY_FIGURE = "population_study/summary/power.png"
POPULATION_STUDY_TABLES = (
    ("power.tsv", "Detection probability per N of every pair, and of any false (null) pair"),
    ("order_summary.tsv", "How often the four chapter-5 configurations keep the thesis's NRMSD order"),
    ("spread.tsv", "Spread of each Table 4.1 parameter per N (SD of log|x|, fold-variation)"),
    ("model_pairs.tsv", "Population model: rank correlations of the fitted animals and of the generating copula"),
    ("model_marginals.tsv", "Population model: log-normal marginals"),
    ("protocol.tsv", "What was run (scale, sizes, replicates, protocol)"),
)
POPULATION_STUDY_OUTPUTS = (POPULATION_STUDY_FIGURE,) + tuple(
    f"population_study/summary/{name}" for name, _ in POPULATION_STUDY_TABLES)
