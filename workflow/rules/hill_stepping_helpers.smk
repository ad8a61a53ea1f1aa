# Helpers of workflow/rules/hill_stepping.smk (functions only, so that the rule file holds rules only).

HILL = config["hill_stepping"]
HILL_DIR = RESULTS / "hill_stepping"


def hill_param_animals(animal=None):
    """Animals whose parameters.tsv a job reads: the chapter-5 animals (for the means) and the animal."""
    sims = simulation_animals()
    return sims + ([animal] if animal and animal not in sims else [])


def hill_figure_animal(*_):
    valid = valid_animals()
    a = str(HILL.get("figure_animal", ""))
    return a if a in valid else (valid[0] if valid else a)


def _hill_animal(wc):
    """The job's animal: its wildcard, or (pooled video) the figure animal."""
    return getattr(wc, "animal", None) or hill_figure_animal()


HILL_MODEL_INPUTS = dict(
    manifest=lambda wc: manifest_of(_hill_animal(wc)),
    params=lambda wc: [str(RESULTS / "fits" / a / FIT_PARAMETERS) for a in hill_param_animals(_hill_animal(wc))],
    paradigms=per_simulation_animal(str(SIM / "{animal}" / "activation_paradigms.tsv")),
)
HILL_MODEL_PARAMS = dict(
    animal=_hill_animal,
    param_animals=lambda wc: hill_param_animals(_hill_animal(wc)),
    sim_animals=simulation_animals,
    folder=lambda wc: str(RAW / _hill_animal(wc)),
)
