"""Rule hill_stepping_animal: the animal's individual fitted extensor drives the middle leg (own files only)."""
from insectmodel.logs import script_logging
from insectmodel.stepping import hill_pipeline

with script_logging(snakemake.log[0]) as log:
    animal = snakemake.params.animal
    own, source = hill_pipeline.own_model_from_inputs(animal, dict(snakemake.input.items()), log=log)
    out = {k: getattr(snakemake.output, k) for k in ("runs", "trajectory", "robustness")}
    hill_pipeline.run_animal(snakemake.config, animal, own, source, snakemake.params.folder, out, log=log)
