# Stage: chapter 4 pooled results (issue 4): Table 4.1, R^2 summary, Spearman analysis, figures
# 3.4-3.16 (example muscle, config population.example_animal) and 4.1-4.11. Pooled rules take only the
# animals that passed validation (per_valid_animal); population_animals.tsv lists who was left out.

EXAMPLE_ANIMAL = config["population"]["example_animal"]
FIGS_3 = ["fig_3_4", "fig_3_6", "fig_3_7", "fig_3_9", "fig_3_11", "fig_3_12", "fig_3_14", "fig_3_15", "fig_3_16"]
FIGS_4 = [f"fig_4_{n}" for n in range(1, 12)]


rule population_tables:
    input:
        parameters=per_valid_animal(str(RESULTS / "fits" / "{animal}" / FIT_PARAMETERS)),
        quality=per_valid_animal(str(RESULTS / "fits" / "{animal}" / "quality.tsv")),
        extraction=per_valid_animal(str(RESULTS / "extraction" / "{animal}" / "summary.json")),
    output:
        table_4_1=report(RESULTS / "tables" / "table_4_1.tsv", caption="../report/table_4_1.rst", category="Chapter 4"),
        r2=report(
            RESULTS / "tables" / "r2_summary_chapter_3.tsv",
            caption="../report/r2_summary_chapter_3.rst",
            category="Chapter 3",
        ),
        spearman=report(
            RESULTS / "tables" / "spearman_chapter_4.tsv",
            caption="../report/spearman_chapter_4.rst",
            category="Chapter 4",
        ),
        weak=RESULTS / "tables" / "weak_correlations_4_4_1.tsv",
        alpha=RESULTS / "tables" / "spearman_alpha.tsv",
        ranges=RESULTS / "tables" / "chapter_4_ranges.tsv",
        fig_3_12_r2=RESULTS / "tables" / "fig_3_12_r2.tsv",
        animals=RESULTS / "tables" / "population_animals.tsv",
    log:
        "logs/population/tables.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("population_tables.py"),  # its library code (common.smk)
        all_animals=ANIMALS,
        example_animal=EXAMPLE_ANIMAL,
    script:
        "../scripts/population_tables.py"


rule chapter_3_figures:
    input:
        points=RESULTS / "extraction" / EXAMPLE_ANIMAL / "points.tsv",
        parameters=RESULTS / "fits" / EXAMPLE_ANIMAL / FIT_PARAMETERS,
        intermediate=RESULTS / "fits" / EXAMPLE_ANIMAL / "intermediate.tsv",
    output:
        **_fig_outputs(FIGS_3, 3),
    log:
        "logs/population/chapter_3_figures.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("chapter_3_figures.py"),  # its library code (common.smk)
        animal=EXAMPLE_ANIMAL,
    script:
        "../scripts/chapter_3_figures.py"


rule chapter_4_figures:
    input:
        parameters=per_valid_animal(str(RESULTS / "fits" / "{animal}" / FIT_PARAMETERS)),
        points=per_valid_animal(str(RESULTS / "extraction" / "{animal}" / "points.tsv")),
    output:
        **_fig_outputs(FIGS_4, 4),
    log:
        "logs/population/chapter_4_figures.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("chapter_4_figures.py"),  # its library code (common.smk)
        example=EXAMPLE_ANIMAL,
    script:
        "../scripts/chapter_4_figures.py"


ALL_TARGETS.extend(
    [str(RESULTS / "tables" / f"{t}.tsv") for t in ("table_4_1", "r2_summary_chapter_3", "spearman_chapter_4")]
    + [str(RESULTS / "figures" / f"{k}.png") for k in FIGS_3 + FIGS_4]
)


# ---- recovery check against the virtual lab (synthetic animals only) --------------------------
# The ideal fit: this stage's own extraction + fits on the virtual lab's noise-free regeneration of the
# animal (rule virtual_lab_ideal_animal). Only rule recovery_table reads the ground-truth files.
GROUND_TRUTH = Path(config["population"]["ground_truth_dir"])


rule ideal_fit_animal:
    input:
        raw=RESULTS / "virtual_lab" / "ideal" / "{animal}",
    output:
        points=RESULTS / "ideal" / "{animal}" / "points.tsv",
        parameters=RESULTS / "ideal" / "{animal}" / "parameters.tsv",
        quality=RESULTS / "ideal" / "{animal}" / "quality.tsv",
    log:
        "logs/population/ideal_fit_{animal}.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("ideal_fit_animal.py"),  # its library code (common.smk)
        outdir=lambda wc: str(RESULTS / "ideal" / wc.animal),
    script:
        "../scripts/ideal_fit_animal.py"


rule recovery_table:
    input:
        recovered=per_synthetic_animal(str(RESULTS / "fits" / "{animal}" / "parameters.tsv")),
        corrected=per_synthetic_animal(str(RESULTS / "fits" / "{animal}" / "parameters_corrected.tsv")),
        ideal=per_synthetic_animal(str(RESULTS / "ideal" / "{animal}" / "parameters.tsv")),
        truth=per_synthetic_animal(str(GROUND_TRUTH / "{animal}.yaml")),
    output:
        table=report(RESULTS / "tables" / "recovery.tsv", caption="../report/recovery.rst", category="Chapter 4"),
        summary=report(
            RESULTS / "tables" / "recovery_summary.tsv", caption="../report/recovery.rst", category="Chapter 4"
        ),
        spearman=RESULTS / "tables" / "spearman_recovery.tsv",
    log:
        "logs/population/recovery.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("recovery_table.py"),  # its library code (common.smk)
    script:
        "../scripts/recovery_table.py"


ALL_TARGETS.append(str(RESULTS / "tables" / "recovery_summary.tsv"))
