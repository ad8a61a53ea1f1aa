"""Rule population_study_activation: chapter-5 activation dynamics of one synthetic animal."""
from insectmodel.logs import script_logging
from insectmodel.population.study_jobs import chapter_5_activation, study_config

with script_logging(snakemake.log[0]) as log:
    cfg = study_config(snakemake.config, snakemake.params.rep_dir)
    status = chapter_5_activation(snakemake.input.raw, snakemake.wildcards.animal, snakemake.input.fits, cfg,
                                  snakemake.output.trials, snakemake.output.paradigms, snakemake.output.status)
    log.info("%s: ok=%s %s", status["animal"], status["ok"], status["reason"])
