"""Rules hill_stepping_animal / hill_stepping_population: the fitted extensor drives the middle leg."""
from insectmodel.logs import script_logging
from insectmodel.stepping import hill_pipeline

with script_logging(snakemake.log[0]) as log:
    animal = snakemake.params.animal
    params = dict(zip(snakemake.params.param_animals, snakemake.input.params))
    paradigms = dict(zip(snakemake.params.sim_animals, snakemake.input.paradigms))
    out = {k: getattr(snakemake.output, k, None) for k in ("runs", "trajectory", "robustness")}
    hill_pipeline.run_animal(snakemake.config, animal, params, paradigms, snakemake.params.folder, out, log=log)
