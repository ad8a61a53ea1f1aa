"""Rule simulation_activation: optimise the activation dynamics of one animal's chapter-5 trials."""
from pathlib import Path

from insectmodel.logs import script_logging
from insectmodel.simulation.pipeline import run_activation

with script_logging(snakemake.log[0]) as log:
    animal = snakemake.wildcards.animal
    # results/fits/<animal>/parameters.tsv of this animal; the others' only where its own fit lacks a parameter
    params = {Path(p).parent.name: p for p in [snakemake.input.params, *snakemake.input.donors]}
    df = run_activation(snakemake.params.folder, params[animal], snakemake.config,
                        snakemake.output.trials, snakemake.output.paradigms, log, all_params=params)
    log.info("%s: activation dynamics of %d trials", animal, len(df))
