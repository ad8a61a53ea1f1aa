"""Rule population_study_gather_fits: one replicate's fitted parameters in one table."""
from insectmodel.logs import script_logging
from insectmodel.population.study_jobs import gather_fits

with script_logging(snakemake.log[0]) as log:
    animals = list(snakemake.params.animals)
    df = gather_fits(animals, dict(zip(animals, snakemake.input.params)), dict(zip(animals, snakemake.input.status)),
                     snakemake.output.fits)
    log.info("%d animals, %d usable", len(df), int(df["usable"].sum()))
