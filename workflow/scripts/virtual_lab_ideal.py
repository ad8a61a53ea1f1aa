"""Rule virtual_lab_ideal_animal: noise-free regeneration of one synthetic animal."""
from insectmodel.logs import script_logging
from insectmodel.virtual_lab.generate import generate_animal, make_animal
from insectmodel.virtual_lab.settings import load_settings

with script_logging(snakemake.log[0]) as log:
    settings = load_settings(snakemake.input.settings)
    animal = snakemake.wildcards.animal
    seed = int(snakemake.params.seed)
    va = make_animal(animal, seed, settings)
    # gzip level 1: an intermediate read only by ideal_fit_animal; same decompressed bytes (issue 16)
    generate_animal(va, seed, snakemake.output[0], noise=False, settings=settings, compresslevel=1)
    log.info("noise-free %s (seed %d) -> %s", animal, seed, snakemake.output[0])
