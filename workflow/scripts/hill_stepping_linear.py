"""Rule hill_stepping_linear: the linear-muscle references of the muscle-driven stepping runs."""
from insectmodel.logs import script_logging
from insectmodel.stepping import hill_pipeline

with script_logging(snakemake.log[0]) as log:
    hill_pipeline.run_linear(snakemake.config, dict(snakemake.output), log=log)
