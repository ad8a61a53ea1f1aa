"""Rule simulation_population_models: every chapter-5 animal's own model in one file (pooled)."""
from insectmodel.logs import script_logging
from insectmodel.simulation.pipeline import write_population_models

with script_logging(snakemake.log[0]) as log:
    animals = list(snakemake.params.animals)
    own = write_population_models(dict(zip(animals, snakemake.input.params)),
                                  dict(zip(animals, snakemake.input.paradigms)), snakemake.output[0], log)
    log.info("own models of %d animals: %s", len(own), ",".join(own))
