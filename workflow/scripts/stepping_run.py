"""Rules stepping_run / stepping_run_half_dt / stepping_run_quarter_dt: simulate one condition at dt / dt_divisor."""
from insectmodel.logs import script_logging
from insectmodel.stepping import pipeline

with script_logging(snakemake.log[0]) as log:
    section = snakemake.params.section
    divisor = int(snakemake.params.dt_divisor)
    pipeline.run_condition(
        section,
        snakemake.wildcards.condition,
        snakemake.output.run if divisor == 1 else None,
        snakemake.output.transitions,
        snakemake.output.info,
        timestep_s=section["timestep_s"] / divisor,
        log=log,
    )
