# Helpers shared by all stages: animal discovery, validation gating, target lists.
import json
from pathlib import Path

from insectmodel.provenance import code_digest
from insectmodel.rawdata import discover_animals, discover_rejected_folders

RAW = Path(config["raw_data_dir"])
RESULTS = Path(config["results_dir"])
REPORTS = Path(config["reports_dir"])
# Software environment of every rule (relative to workflow/rules/; see workflow/envs/insectmodel.yaml)
ENV = "../envs/insectmodel.yaml"

# One folder per animal under raw_data/: adding a folder adds the animal everywhere.
ANIMALS = discover_animals(RAW)
# Folders whose names the workflow cannot carry (or symlinked folders): listed as rejected in the
# validation summary and the report, never given to a rule (issue 11).
REJECTED_FOLDERS = [list(r) for r in discover_rejected_folders(RAW)]


# Library code as a job parameter: Snakemake reruns a job when its params change (default rerun trigger), but
# it does not see the library code its script calls. Each rule passes code=code_version("<script>.py"), the
# digest of the script and of every insectmodel module and data file it can run (insectmodel.provenance), so
# that after a code change a plain `snakemake` reruns exactly the jobs whose code changed, and what follows them.
SCRIPTS = Path(workflow.current_basedir).parent / "scripts"


def code_version(script):
    return code_digest(SCRIPTS / script)


wildcard_constraints:
    animal="[A-Za-z0-9_-]+",


def raw_files_of(animal):
    """Every file of one animal folder, so that a changed trace re-runs its animal."""
    folder = RAW / animal
    # symlinks are not followed (validation rejects the trials that name one)
    return sorted(str(p) for p in folder.rglob("*") if p.is_file() and not p.is_symlink())


def animal_raw_files(wildcards):
    return raw_files_of(wildcards.animal)


# One input per animal for every job after validation (issue 16). validate_animal (the only rule that
# lists the raw files) writes this manifest of every raw file (path, bytes, sha256). It is rewritten
# whenever a raw file is added, removed or changed (validation reruns), so downstream jobs rerun exactly
# when they would with the raw files as inputs, and Snakemake checks one file per job instead of ~36.
MANIFEST = RESULTS / "validation" / "{animal}.manifest.tsv"


def manifest_of(animal):
    return str(MANIFEST).format(animal=animal)


# Verdicts read once per Snakemake process. checkpoints.get() succeeds only once the animal's validation job
# is done or up to date in this run (its output is then final for the run), so a cached verdict never goes
# stale, and before that get() raises as before. Without the cache every per-animal input function that asks
# which animals are valid re-read every animal's status file: O(N^2) file reads in the number of animals.
_VALIDATION_VERDICTS = {}


def animal_passed_validation(animal):
    """Read the validation checkpoint's verdict for one animal (evaluated at run time)."""
    verdict = _VALIDATION_VERDICTS.get(animal)
    if verdict is None:
        status = checkpoints.validate_animal.get(animal=animal).output.status
        with open(status) as fh:
            verdict = _VALIDATION_VERDICTS[animal] = bool(json.load(fh)["valid"])
    return verdict


def valid_animals(*_):
    """Animals that passed validation: the input list of every pooled stage."""
    return [a for a in ANIMALS if animal_passed_validation(a)]


def per_valid_animal(pattern):
    """Input function: `pattern` expanded over the animals that passed validation."""

    def _inputs(wildcards):
        return [pattern.format(animal=a) for a in valid_animals()]

    return _inputs


# Stages append their final targets here (a list of str or input functions).
ALL_TARGETS = []


def validation_targets():
    """Every animal's validation verdict plus the summary (known before anything runs)."""
    targets = [str(RESULTS / "validation" / f"{a}.status.json") for a in ANIMALS]
    targets.append(str(RESULTS / "validation" / "summary.tsv"))
    return targets


def static_targets():
    """Final targets that do not depend on which animals passed validation."""
    return [str(t) for t in ALL_TARGETS if not callable(t)]


def all_targets(wildcards):
    """The stages' animal-dependent targets; evaluating them needs the validation checkpoints."""
    targets = []
    for t in ALL_TARGETS:
        if callable(t):
            targets.extend(t(wildcards))
    return targets


# ---- stage helpers (kept here so that rule files hold rules only; `snakemake --lint`) ----------


def _fig_outputs(keys, chapter):
    """report()-flagged figure outputs results/figures/<key>.png with caption workflow/report/<key>.rst,
    and their SVG twins <key>_svg (insectmodel.plotting.save_figure writes both)."""
    return {
        **{
            k: report(
                str(RESULTS / "figures" / f"{k}.png"), caption=f"../report/{k}.rst", category=f"Chapter {chapter}"
            )
            for k in keys
        },
        **{f"{k}_svg": str(RESULTS / "figures" / f"{k}.svg") for k in keys},
    }


# chapter 5: animals with physiological trials
from functools import lru_cache

from insectmodel.simulation.experiments import has_physiological_data


@lru_cache(maxsize=None)
def _has_physiological(animal):
    return has_physiological_data(RAW / animal)


def simulation_animals(*_):
    """Animals that passed validation and have chapter-5 (physiological) trials."""
    return [a for a in valid_animals() if _has_physiological(a)]


def per_simulation_animal(pattern):
    def _inputs(wildcards):
        return [pattern.format(animal=a) for a in simulation_animals()]

    return _inputs


def _fit_parameters_of(animal):
    """results/fits/<animal>/parameters.tsv once it is made. A finished, up-to-date fit (newer than its
    inputs) is read directly; otherwise through the fit_animal checkpoint, so that the asking job is
    re-evaluated after the fit. (Snakemake 9 does not re-evaluate a job that asks a finished checkpoint
    when the job itself appears only after the validation checkpoints: its input stays <TBD>.)"""
    path = RESULTS / "fits" / animal / "parameters.tsv"
    inputs = [RESULTS / "extraction" / animal / "points.tsv", RESULTS / "validation" / f"{animal}.status.json"]
    if path.is_file() and all(p.is_file() and p.stat().st_mtime <= path.stat().st_mtime for p in inputs):
        return str(path)
    return checkpoints.fit_animal.get(animal=animal).output.parameters


def simulation_parameter_animals(wildcards):
    """Whose parameters.tsv a chapter-5 per-animal job reads: the animal's own, and every chapter-5
    animal's only when its own fit lacks a parameter (filled with their mean). So adding an animal does
    not rerun another animal's activation search."""
    return parameter_animals_of(wildcards.animal)


def parameter_animals_of(a):
    from insectmodel.simulation.pipeline import needs_fallback

    if not needs_fallback(_fit_parameters_of(a)):
        return [a]
    others = simulation_animals()
    return others + ([a] if a not in others else [])


def simulation_parameter_inputs(wildcards):
    """The other animals' parameters.tsv where the animal's own fit lacks a parameter, else none."""
    return [
        str(RESULTS / "fits" / a / FIT_PARAMETERS)
        for a in simulation_parameter_animals(wildcards)
        if a != wildcards.animal
    ]


# recovery check: synthetic animals with ground truth (only rule recovery_table reads it)
GROUND_TRUTH = Path(config["population"]["ground_truth_dir"])


def synthetic_valid_animals(*_):
    seeds = config.get("virtual_lab", {}).get("seeds", {})
    return [a for a in valid_animals() if a in seeds and (GROUND_TRUTH / f"{a}.yaml").is_file()]


def per_synthetic_animal(pattern):
    return lambda wc: [pattern.format(animal=a) for a in synthetic_valid_animals()]
