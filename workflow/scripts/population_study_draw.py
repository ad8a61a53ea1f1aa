"""Rule population_study_draw: one replicate's synthetic population (generator side)."""
from insectmodel.logs import script_logging
from insectmodel.population.study_jobs import draw_replicate

with script_logging(snakemake.log[0]) as log:
    df = draw_replicate(snakemake.input.model, int(snakemake.params.n), int(snakemake.params.seed),
                        snakemake.output.population)
    log.info("replicate %s: %d animals, seed %d", snakemake.wildcards.rep, len(df), snakemake.params.seed)
