"""Rule stepping_summary: cycles, period, CV, conformity and the dt/2 and dt/4 checks per condition."""
from insectmodel.logs import script_logging
from insectmodel.stepping import pipeline

with script_logging(snakemake.log[0]):
    pipeline.summary(snakemake.params.section, snakemake.params.conditions, snakemake.input.transitions,
                     snakemake.input.half_dt, snakemake.output[0],
                     quarter_dt_transitions=list(snakemake.input.quarter_dt) or None)  # dt/4: opt-in
