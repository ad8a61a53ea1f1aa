"""Rule hill_stepping_population: the all-averaged configuration (chapter-5 means) drives the middle leg."""
from insectmodel.logs import script_logging
from insectmodel.stepping import hill_pipeline

with script_logging(snakemake.log[0]) as log:
    hill_pipeline.run_population(snakemake.config, snakemake.input.population, dict(snakemake.output), log=log)
