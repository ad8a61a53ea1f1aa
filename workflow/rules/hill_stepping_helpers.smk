# Helpers of workflow/rules/hill_stepping.smk (functions only, so that the rule file holds rules only).

HILL = config["hill_stepping"]
HILL_DIR = RESULTS / "hill_stepping"


def hill_own_model_inputs(animal):
    """Inputs of the animal's individual model (hill_pipeline.own_model), its own files where it has them: a
    chapter-5 animal's own_models.json; an animal without chapter-5 activation dynamics (no physiological
    trials) its parameters.tsv (and the chapter-5 animals' where its fit lacks a parameter) and the pooled
    population_models.json for the mean activation dynamics. So adding an animal reruns no other chapter-5
    animal's individual-model runs (issue 16)."""
    if animal in simulation_animals():
        return {"own": str(SIM / animal / "own_models.json")}
    return {
        "params": [str(RESULTS / "fits" / a / FIT_PARAMETERS) for a in parameter_animals_of(animal)],
        "population": str(SIM / "population_models.json"),
    }


def hill_figure_animal(*_):
    valid = valid_animals()
    a = str(HILL.get("figure_animal", ""))
    return a if a in valid else (valid[0] if valid else a)


def _hill_animal(wc):
    """The job's animal: its wildcard, or (pooled video) the figure animal."""
    return getattr(wc, "animal", None) or hill_figure_animal()


def hill_own_inputs(wildcards):
    return {"manifest": manifest_of(_hill_animal(wildcards)), **hill_own_model_inputs(_hill_animal(wildcards))}


HILL_MODEL_PARAMS = dict(
    animal=_hill_animal,
    folder=lambda wc: str(RAW / _hill_animal(wc)),
)
