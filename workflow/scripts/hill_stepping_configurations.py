"""Rule hill_stepping_configurations: the averaged chapter-5 configurations of one animal drive the middle leg."""
from insectmodel.logs import script_logging
from insectmodel.stepping import hill_pipeline

with script_logging(snakemake.log[0]) as log:
    animal = snakemake.params.animal
    own, source = hill_pipeline.own_model_from_inputs(animal, dict(snakemake.input.items()), log=log)
    hill_pipeline.run_configurations(snakemake.config, animal, own, source, snakemake.input.pooled,
                                     snakemake.params.folder, snakemake.input.own_runs, snakemake.output.runs,
                                     log=log)
