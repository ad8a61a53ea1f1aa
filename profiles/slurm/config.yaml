# Snakemake profile for a SLURM cluster (snakemake-executor-plugin-slurm; pip install -e ".[cluster]").
#
#   snakemake --profile profiles/slurm                      # the whole reproduction
#   snakemake --profile profiles/slurm population_study     # any target, unchanged
#
# Site settings go on the command line or into default-resources below, e.g.
#   snakemake --profile profiles/slurm --default-resources slurm_account=mylab slurm_partition=short
# How the numbers were measured, the grouping, and why the results are byte-identical to a local run:
# docs/cluster.md.
executor: slurm
# at most this many SLURM jobs queued or running at once
jobs: 100
# a finished job's files may take a moment to appear on the submit host of a network file system
latency-wait: 60
# the pipeline's own scripts print what failed; keep going with the other animals' jobs
keep-going: true
printshellcmds: false
# CPUs of one submission: a group job (below) runs its members on this many cores, in layers
cores: 2
# memory of one submission (mem_mb is a per-submission resource, Snakemake's default scope "local"):
# a group job packs its members so that those running at the same time stay below it
resources:
  mem_mb: 4000
# rules the measured block below does not list (a new rule), until the block is measured again
default-resources:
  mem_mb: 2000
  runtime: 30
# Many short per-animal jobs would flood the scheduler (each SLURM job also starts Snakemake twice,
# about 10-20 s): they run as group jobs, several animals per submission. A group's members are
# connected jobs (one animal's extraction -> fits) or, with group-components, several such chains.
groups:
  validate_animal: animal_validation
  extract_animal: per_animal
  fit_animal: per_animal
  fit_animal_corrected: per_animal
  virtual_lab_ideal_animal: per_animal
  ideal_fit_animal: per_animal
  report_animal_traces: per_animal
  stepping_figure: chapter_2_tables
  stepping_state_table: chapter_2_tables
  # population study (issue 17, opt-in): per synthetic animal the virtual lab -> fits chain, then its chapter-5
  # activation, then its configuration models; each stage several animals per submission
  population_study_virtual_lab: population_animal
  population_study_fit: population_animal
  population_study_activation: population_activation
  population_study_models: population_models
group-components:
  animal_validation: 10
  per_animal: 5
  chapter_2_tables: 8
  population_animal: 10
  population_activation: 10
  population_models: 20
# the cluster runs the population study at its full size (config population_study.scales.full: N up to 80,
# 100 replicates); nothing else in the config changes
config:
  - "population_study={'scale': 'full'}"
# BEGIN measured (written by benchmarks/measure_rule_resources.py --write; do not edit by hand)
# measured 2026-12-18 on vm (2 cores, shared) from the 360 finished jobs of one run
# of the default config; Snakemake process 249 MiB. Policy: mem_mb = 1.5 x peak RSS (script + child) + 499 MiB,
# rounded up to 100, >= 500; runtime = 2.0 x longest job + 60 s, in minutes, >= 5.
# Per-job numbers: profiles/slurm/measured_resources.tsv
# hill_stepping* rules: measured 2026-12-18 on vm from the 22 jobs of one run in work/ (rules hill_stepping*; same policy)
# NOT MEASURED (no finished job in the measured run; default-resources apply): population_study, stepping_run_quarter_dt
set-threads:
  chapter_3_figures: 1
  chapter_4_figures: 1
  chapter_5_printed_numbers: 1
  extract_animal: 1
  fit_animal: 1
  fit_animal_corrected: 1
  hill_stepping_animal: 1
  hill_stepping_configurations: 1
  hill_stepping_linear: 1
  hill_stepping_population: 1
  hill_stepping_summary: 1
  hill_stepping_video: 1
  ideal_fit_animal: 1
  kinetics_animal: 1
  population_study_activation: 1
  population_study_draw: 1
  population_study_fit: 1
  population_study_gather_activation: 1
  population_study_gather_fits: 1
  population_study_model: 1
  population_study_models: 1
  population_study_summary: 1
  population_study_virtual_lab: 1
  population_tables: 1
  power_law_fig_4_7: 1
  recovery_table: 1
  report_animal_page: 1
  report_animal_traces: 1
  report_index: 1
  report_schematics: 1
  simulation_activation: 1
  simulation_models: 1
  simulation_own_models: 1
  simulation_population_models: 1
  simulation_summary: 1
  stepping_figure: 1
  stepping_robustness: 1
  stepping_run: 1
  stepping_run_half_dt: 1
  stepping_state_table: 1
  stepping_summary: 1
  stepping_table_2_1: 1
  stepping_video: 1
  stepping_working_point: 1
  validate_animal: 1
  validation_summary: 1
  virtual_lab_ideal_animal: 1
  virtual_lab_review: 1
set-resources:
  chapter_3_figures: {mem_mb: 900, runtime: 5}
  chapter_4_figures: {mem_mb: 1000, runtime: 5}
  chapter_5_printed_numbers: {mem_mb: 800, runtime: 5}
  extract_animal: {mem_mb: 800, runtime: 5}
  fit_animal: {mem_mb: 800, runtime: 5}
  fit_animal_corrected: {mem_mb: 800, runtime: 5}
  hill_stepping_animal: {mem_mb: 1200, runtime: 5}
  hill_stepping_configurations: {mem_mb: 1100, runtime: 5}
  hill_stepping_linear: {mem_mb: 900, runtime: 5}
  hill_stepping_population: {mem_mb: 1200, runtime: 5}
  hill_stepping_summary: {mem_mb: 1000, runtime: 5}
  hill_stepping_video: {mem_mb: 1700, runtime: 5}
  ideal_fit_animal: {mem_mb: 800, runtime: 5}
  kinetics_animal: {mem_mb: 700, runtime: 5}
  population_study_activation: {mem_mb: 1000, runtime: 5}
  population_study_draw: {mem_mb: 800, runtime: 5}
  population_study_fit: {mem_mb: 1000, runtime: 5}
  population_study_gather_activation: {mem_mb: 800, runtime: 5}
  population_study_gather_fits: {mem_mb: 800, runtime: 5}
  population_study_model: {mem_mb: 800, runtime: 5}
  population_study_models: {mem_mb: 900, runtime: 5}
  population_study_summary: {mem_mb: 800, runtime: 5}
  population_study_virtual_lab: {mem_mb: 1100, runtime: 5}
  population_tables: {mem_mb: 800, runtime: 5}
  power_law_fig_4_7: {mem_mb: 800, runtime: 5}
  recovery_table: {mem_mb: 800, runtime: 5}
  report_animal_page: {mem_mb: 700, runtime: 5}
  report_animal_traces: {mem_mb: 800, runtime: 5}
  report_index: {mem_mb: 700, runtime: 5}
  report_schematics: {mem_mb: 800, runtime: 5}
  simulation_activation: {mem_mb: 1000, runtime: 5}
  simulation_models: {mem_mb: 900, runtime: 5}
  simulation_own_models: {mem_mb: 1000, runtime: 5}
  simulation_population_models: {mem_mb: 700, runtime: 5}
  simulation_summary: {mem_mb: 1000, runtime: 5}
  stepping_figure: {mem_mb: 800, runtime: 5}
  stepping_robustness: {mem_mb: 800, runtime: 5}
  stepping_run: {mem_mb: 800, runtime: 5}
  stepping_run_half_dt: {mem_mb: 800, runtime: 5}
  stepping_state_table: {mem_mb: 800, runtime: 5}
  stepping_summary: {mem_mb: 800, runtime: 5}
  stepping_table_2_1: {mem_mb: 800, runtime: 5}
  stepping_video: {mem_mb: 1300, runtime: 5}
  stepping_working_point: {mem_mb: 800, runtime: 7}
  validate_animal: {mem_mb: 800, runtime: 5}
  validation_summary: {mem_mb: 700, runtime: 5}
  virtual_lab_ideal_animal: {mem_mb: 1100, runtime: 5}
  virtual_lab_review: {mem_mb: 800, runtime: 5}
# END measured
