# Helpers of the population study (workflow/rules/population_study.smk, issue 17): settings of the chosen
# scale, the synthetic animals' ids, input functions over a replicate's animals.
from insectmodel.population.study_jobs import replicate_seed, study_settings
from insectmodel.population.synthetic import animal_ids

POP = study_settings(config)
PSD = RESULTS / "population_study"
POP_REPLICATES = [str(r) for r in range(int(POP["replicates"]))]
POP_ANIMALS = animal_ids(POP["n_max"])
POP_SUMMARY = {
    k: str(PSD / "summary" / f"{k}.tsv")
    for k in ("detections", "power", "spread", "nrmsd_order", "order_summary", "animals", "protocol")
}


wildcard_constraints:
    rep="[0-9]+",


def _pop_rep(wc):
    return PSD / f"rep_{wc.rep}"


def _pop_per_animal(pattern):
    """Input function: `pattern` (with {rep} and {a}) over every synthetic animal of the replicate."""
    return lambda wc: [str(pattern).format(rep=wc.rep, a=a) for a in POP_ANIMALS]


def _pop_all(pattern):
    return [str(pattern).format(rep=r, a=a) for r in POP_REPLICATES for a in POP_ANIMALS]
