"""Rule population_study_model: the population model of the fitted animals (issue 17)."""
from pathlib import Path

from insectmodel.logs import script_logging
from insectmodel.population.study_jobs import make_model

with script_logging(snakemake.log[0]) as log:
    paths = {Path(p).parent.name: p for p in snakemake.input.parameters}
    model = make_model(paths, snakemake.params.pairs, snakemake.output.model, snakemake.output.marginals,
                       snakemake.output.pairs, snakemake.params.true_min_abs_rho, snakemake.params.null_max_abs_rho)
    log.info("population model of %s (pairs: %s, nearest positive-definite applied: %s)",
             ", ".join(model.source_animals), model.pairs, model.nearest_pd_applied)
