# Stage: chapter-5 muscle simulations (issue 5): activation dynamics, the four model configurations,
# NRMSD tables, SE compensation, leave-one-animal-out. Animals without physiological trials (J) are
# left out (section 5.3.1: nine muscles A-I).
# Job structure (issue 16): the per-animal jobs read that animal's files only (simulation_activation,
# simulation_own_models); the averaged and leave-one-out configurations need every animal's model, so one
# pooled job writes them all into population_models.json and the per-animal simulation_models jobs read
# it. Adding an animal reruns its own jobs, the pooled ones and the averaged configurations (which change
# by definition), never another animal's activation search. An animal whose chapter-3 fit lacks a
# parameter borrows the other animals' mean (pipeline.load_models_with_fallback): only then its jobs read
# the other animals' parameters (simulation_parameter_inputs in common.smk).
SIM = RESULTS / "simulation"
SIM_OWN_FILES = {
    "se_points": "se_compensation.tsv",
    "traces_png": "traces.png",
    "fig_5_8": "fig_5_8.png",
    "fig_5_9": "fig_5_9.png",
    "fig_5_10": "fig_5_10.png",
    "substituted": "substituted_parameters.tsv",
}


rule simulation_activation:
    input:
        manifest=MANIFEST,
        status=RESULTS / "validation" / "{animal}.status.json",
        params=RESULTS / "fits" / "{animal}" / FIT_PARAMETERS,
        donors=simulation_parameter_inputs,
    output:
        trials=SIM / "{animal}" / "activation_trials.tsv",
        paradigms=SIM / "{animal}" / "activation_paradigms.tsv",
    log:
        "logs/simulation/{animal}_activation.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("simulation_activation.py"),  # its library code (common.smk)
        folder=lambda wc: str(RAW / wc.animal),
    script:
        "../scripts/simulation_activation.py"


rule simulation_own_models:
    input:
        manifest=MANIFEST,
        params=RESULTS / "fits" / "{animal}" / FIT_PARAMETERS,
        donors=simulation_parameter_inputs,
        paradigms=SIM / "{animal}" / "activation_paradigms.tsv",
        points=RESULTS / "extraction" / "{animal}" / "points.tsv",
    output:
        **{k: str(SIM / "{animal}" / v) for k, v in SIM_OWN_FILES.items()},
        **{f"{k}_svg": str(SIM / "{animal}" / v[:-4]) + ".svg" for k, v in SIM_OWN_FILES.items() if v.endswith(".png")},
        own=SIM / "{animal}" / "own_models.json",
    log:
        "logs/simulation/{animal}_own_models.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # .test run: 262 MB peak RSS (job log); the SLURM profile has the full run's
        runtime=2,
    params:
        code=code_version("simulation_own_models.py"),  # its library code (common.smk)
        folder=lambda wc: str(RAW / wc.animal),
    script:
        "../scripts/simulation_own_models.py"


rule simulation_population_models:
    input:
        params=per_simulation_animal(str(RESULTS / "fits" / "{animal}" / FIT_PARAMETERS)),
        paradigms=per_simulation_animal(str(SIM / "{animal}" / "activation_paradigms.tsv")),
    output:
        SIM / "population_models.json",
    log:
        "logs/simulation/population_models.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # .test run: 115 MB peak RSS
        runtime=2,
    params:
        code=code_version("simulation_population_models.py"),  # its library code (common.smk)
        animals=simulation_animals,
    script:
        "../scripts/simulation_population_models.py"


rule simulation_models:
    input:
        manifest=MANIFEST,
        own=SIM / "{animal}" / "own_models.json",
        population=SIM / "population_models.json",
    output:
        nrmsd=SIM / "{animal}" / "nrmsd.tsv",
        traces=SIM / "{animal}" / "traces.tsv",
    log:
        "logs/simulation/{animal}_models.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("simulation_models.py"),  # its library code (common.smk)
        folder=lambda wc: str(RAW / wc.animal),
    script:
        "../scripts/simulation_models.py"


SIM_SUMMARY = {
    "table_5_1": RESULTS / "tables" / "table_5_1.tsv",
    "configurations": RESULTS / "tables" / "configurations.tsv",
    "fig_5_6_tsv": RESULTS / "tables" / "fig_5_6.tsv",
    "per_muscle": RESULTS / "tables" / "configurations_per_muscle.tsv",
    "leave_one_out": RESULTS / "tables" / "leave_one_out.tsv",
    "activation": RESULTS / "tables" / "activation_dynamics.tsv",
    "activation_paradigms": RESULTS / "tables" / "activation_paradigms.tsv",
    "ttests": RESULTS / "tables" / "activation_ttests.tsv",
}
SIM_SUMMARY_FIGS = {f"fig_5_{n}": RESULTS / "figures" / f"fig_5_{n}.png" for n in range(3, 11)}


rule simulation_summary:
    input:
        nrmsd=per_simulation_animal(str(SIM / "{animal}" / "nrmsd.tsv")),
        activation=per_simulation_animal(str(SIM / "{animal}" / "activation_trials.tsv")),
        traces=per_simulation_animal(str(SIM / "{animal}" / "traces.tsv")),
        se_figs=per_simulation_animal(str(SIM / "{animal}" / "fig_5_8.png")),
    output:
        **{
            k: (
                report(str(v), caption=f"../report/simulation_{k}.rst", category="Chapter 5")
                if k in ("table_5_1", "configurations", "leave_one_out")
                else str(v)
            )
            for k, v in SIM_SUMMARY.items()
        },
        **{
            k: report(str(v), caption=f"../report/simulation_{k}.rst", category="Chapter 5")
            for k, v in SIM_SUMMARY_FIGS.items()
        },
        **{f"{k}_svg": str(v.with_suffix(".svg")) for k, v in SIM_SUMMARY_FIGS.items()},
    log:
        "logs/simulation/summary.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("simulation_summary.py"),  # its library code (common.smk)
        animals=simulation_animals,
        sim_dir=str(SIM),
    script:
        "../scripts/simulation_summary.py"


ALL_TARGETS.append(str(SIM_SUMMARY["table_5_1"]))
ALL_TARGETS.append(per_simulation_animal(str(SIM / "{animal}" / "traces.png")))
