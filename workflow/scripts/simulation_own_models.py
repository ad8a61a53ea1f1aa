"""Rule simulation_own_models: one animal's muscle-specific and SE-compensated models (own files only)."""
from pathlib import Path

from insectmodel.logs import script_logging
from insectmodel.simulation.pipeline import SIM_OWN_OUTPUTS, run_own_models

with script_logging(snakemake.log[0]) as log:
    params = {Path(p).parent.name: p for p in [snakemake.input.params, *snakemake.input.donors]}
    out = {k: snakemake.output[k] for k in SIM_OWN_OUTPUTS}
    run_own_models(snakemake.wildcards.animal, snakemake.params.folder, params, snakemake.input.paradigms,
                   snakemake.input.points, snakemake.config, out, log)
