"""Rule population_study_virtual_lab: one synthetic animal's session in the virtual lab (raw recordings)."""
from insectmodel.logs import script_logging
from insectmodel.population.study_jobs import record_animal

with script_logging(snakemake.log[0]) as log:
    va = record_animal(snakemake.input.population, snakemake.wildcards.animal, snakemake.input.settings,
                       snakemake.output[0])
    log.info("%s: recorded to %s", va.animal_id, snakemake.output[0])
