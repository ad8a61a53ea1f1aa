# insectmodel: reproduction of Bluemel (2010) from raw stick-insect muscle recordings.
# Run:  snakemake --cores all
from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/validate.smk"
include: "workflow/rules/extraction.smk"
include: "workflow/rules/kinetics.smk"
include: "workflow/rules/fits.smk"
include: "workflow/rules/population.smk"
include: "workflow/rules/virtual_lab.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/stepping.smk"
include: "workflow/rules/simulation.smk"
include: "workflow/rules/printed_numbers.smk"
include: "workflow/rules/hill_stepping.smk"
include: "workflow/rules/population_study.smk"  # opt-in target population_study (issue 17)


rule all:
    default_target: True
    input:
        # static list first, so that a dry run shows every animal's validation job even before
        # the validation checkpoints have run (the pooled targets below depend on them)
        validation_targets(),
        static_targets(),
        all_targets,
