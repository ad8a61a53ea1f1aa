"""Rule simulation_models: one animal in the averaged and leave-one-out configurations (after the pooled
model file), written with its own models into the animal's NRMSD and trace tables."""
from insectmodel.logs import script_logging
from insectmodel.simulation.pipeline import run_configuration_models

with script_logging(snakemake.log[0]) as log:
    run_configuration_models(snakemake.wildcards.animal, snakemake.params.folder, snakemake.input.population,
                             snakemake.input.own, snakemake.config,
                             {"nrmsd": snakemake.output.nrmsd, "traces": snakemake.output.traces}, log)
