"""Rule population_study_models: one synthetic animal in the four chapter-5 configurations for every N."""
from insectmodel.logs import script_logging
from insectmodel.population.study_jobs import chapter_5_models, study_config

with script_logging(snakemake.log[0]) as log:
    cfg = study_config(snakemake.config, snakemake.params.rep_dir)
    df = chapter_5_models(snakemake.input.raw, snakemake.wildcards.animal, list(snakemake.params.sizes),
                          snakemake.input.fits, snakemake.input.activation, cfg, snakemake.output.nrmsd)
    log.info("%s: %d NRMSD rows", snakemake.wildcards.animal, len(df))
