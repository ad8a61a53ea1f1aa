"""Rule stepping_working_point: +-30 % one-at-a-time box and two-parameter map (issue 14)."""
import logging

from insectmodel.logs import script_logging
from insectmodel.stepping import pipeline

with script_logging(snakemake.log[0]):
    pipeline.working_point(snakemake.params.section, snakemake.output.oat, snakemake.output.map,
                           snakemake.output.summary, snakemake.output.figure, log=logging.getLogger("stepping"))
