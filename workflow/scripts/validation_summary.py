"""Rule validation_summary: one row per animal, which animals enter the pooled stages."""
from insectmodel.logs import script_logging
from insectmodel.validation import summarize

with script_logging(snakemake.log[0]):
    summarize(snakemake.input, snakemake.params.rejected).to_csv(snakemake.output[0], sep="\t", index=False, lineterminator="\n")
