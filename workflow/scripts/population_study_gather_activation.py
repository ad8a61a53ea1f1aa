"""Rule population_study_gather_activation: one replicate's chapter-5 activation dynamics in one table."""
from insectmodel.logs import script_logging
from insectmodel.population.study_jobs import gather_activation

with script_logging(snakemake.log[0]) as log:
    animals = list(snakemake.params.animals)
    df = gather_activation(animals, dict(zip(animals, snakemake.input.paradigms)),
                           dict(zip(animals, snakemake.input.status)), snakemake.output.activation)
    log.info("%d animals, %d with chapter-5 activation dynamics", len(df), int(df["ok"].sum()))
