# Stage: muscle-driven stepping (issue 15). The fitted extensor of every valid animal (chapters 3-5) is
# the FT extensor of the chapter-2 middle leg. Library: insectmodel.stepping.hill_pipeline.
# Per valid animal: the individual model x conditions (also at dt/2 and under noise) from the animal's own
# files (hill_stepping_animal), then the averaged configurations from the pooled chapter-5 models
# (hill_stepping_configurations); once: the all-averaged configuration and the linear-muscle references;
# pooled tables, figures, video.


include: "hill_stepping_helpers.smk"


rule hill_stepping_animal:
    input:
        unpack(hill_own_inputs),
    output:
        runs=HILL_DIR / "{animal}" / "own_runs.tsv",
        trajectory=HILL_DIR / "{animal}" / "trajectory.tsv",
        robustness=HILL_DIR / "{animal}" / "robustness.tsv",
    log:
        "logs/hill_stepping/{animal}.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: job logs (resources: line), docs/development.md
        runtime=3,
    params:
        **HILL_MODEL_PARAMS,
        code=code_version("hill_stepping_animal.py"),  # its library code (common.smk)
    script:
        "../scripts/hill_stepping_animal.py"


# The averaged configurations of one animal (Fig 5.1: fmax_averaged, fmax_specific) need the chapter-5 means,
# so they rerun when an animal joins the means; the individual model's runs above do not.
rule hill_stepping_configurations:
    input:
        unpack(hill_own_inputs),
        own_runs=HILL_DIR / "{animal}" / "own_runs.tsv",
        pooled=SIM / "population_models.json",
    output:
        runs=HILL_DIR / "{animal}" / "runs.tsv",
    log:
        "logs/hill_stepping/{animal}_configurations.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # as hill_stepping_animal (same process shape, fewer runs)
        runtime=2,
    params:
        **HILL_MODEL_PARAMS,
        code=code_version("hill_stepping_configurations.py"),  # its library code (common.smk)
    script:
        "../scripts/hill_stepping_configurations.py"


rule hill_stepping_population:
    input:
        population=SIM / "population_models.json",
    output:
        runs=HILL_DIR / "population" / "runs.tsv",
    log:
        "logs/hill_stepping/population.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: job logs (resources: line), docs/development.md
        runtime=2,
    params:
        code=code_version("hill_stepping_population.py"),  # its library code (common.smk)
    script:
        "../scripts/hill_stepping_population.py"


rule hill_stepping_linear:
    output:
        runs=HILL_DIR / "linear" / "runs.tsv",
        trajectory=HILL_DIR / "linear" / "trajectory.tsv",
        robustness=HILL_DIR / "linear" / "robustness.tsv",
    log:
        "logs/hill_stepping/linear.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: job logs (resources: line), docs/development.md
        runtime=2,
    params:
        code=code_version("hill_stepping_linear.py"),  # its library code (common.smk)
    script:
        "../scripts/hill_stepping_linear.py"


HILL_OUT = {
    "table": RESULTS / "tables" / "hill_stepping.tsv",
    "answers": RESULTS / "tables" / "hill_stepping_answers.tsv",
    "criteria": RESULTS / "tables" / "hill_stepping_criteria.tsv",
    "timing": RESULTS / "tables" / "hill_stepping_timing.tsv",
    "robustness": RESULTS / "tables" / "hill_stepping_robustness.tsv",
    "tolerance": RESULTS / "tables" / "hill_stepping_tolerance.tsv",
    "motor_rates": RESULTS / "tables" / "hill_stepping_motor_rates.tsv",
    "kinematics": RESULTS / "figures" / "hill_stepping_kinematics.png",
    "period_robustness": RESULTS / "figures" / "hill_stepping_period_robustness.png",
}


rule hill_stepping_summary:
    input:
        runs=per_valid_animal(str(HILL_DIR / "{animal}" / "runs.tsv")),
        trajectory=per_valid_animal(str(HILL_DIR / "{animal}" / "trajectory.tsv")),
        robustness=per_valid_animal(str(HILL_DIR / "{animal}" / "robustness.tsv")),
        population=HILL_DIR / "population" / "runs.tsv",
        linear_runs=HILL_DIR / "linear" / "runs.tsv",
        linear_trajectory=HILL_DIR / "linear" / "trajectory.tsv",
        linear_robustness=HILL_DIR / "linear" / "robustness.tsv",
        patterns=lambda wc: [
            str(p) for a in simulation_animals() for p in sorted((RAW / a / "patterns").glob("physiological_*.csv"))
        ],
    output:
        **{k: str(v) for k, v in HILL_OUT.items()},
    log:
        "logs/hill_stepping/summary.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: job logs (resources: line), docs/development.md
        runtime=2,
    params:
        code=code_version("hill_stepping_summary.py"),  # its library code (common.smk)
        animals=valid_animals,
        pattern_animals=lambda wc: [
            a for a in simulation_animals() for p in sorted((RAW / a / "patterns").glob("physiological_*.csv"))
        ],
    script:
        "../scripts/hill_stepping_summary.py"


rule hill_stepping_video:
    input:
        unpack(hill_own_inputs),
    output:
        video=RESULTS / "figures" / "hill_stepping_video.mp4",
    log:
        "logs/hill_stepping/video.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: job logs (resources: line), docs/development.md
        runtime=2,
    params:
        **HILL_MODEL_PARAMS,
        code=code_version("hill_stepping_video.py"),  # its library code (common.smk)
    script:
        "../scripts/hill_stepping_video.py"


ALL_TARGETS.append(str(HILL_OUT["table"]))
ALL_TARGETS.append(str(RESULTS / "figures" / "hill_stepping_video.mp4"))
