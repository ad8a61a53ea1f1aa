"""Rule population_study_fit: validation, extraction and fits of one synthetic animal (its raw recordings only)."""
from pathlib import Path

from insectmodel.logs import script_logging
from insectmodel.population.study_jobs import analyse_animal, study_config

with script_logging(snakemake.log[0]) as log:
    rep_dir = Path(snakemake.output.validation).parent.parent
    cfg = study_config(snakemake.config, rep_dir)
    out = {k: snakemake.output[k] for k in ("validation", "validation_status", "points", "parameters", "quality",
                                             "status")}
    status = analyse_animal(snakemake.input.raw, cfg, out)
    log.info("%s: valid=%s fitted=%s %s", status["animal"], status["valid"], status["fitted"], status["reason"])
