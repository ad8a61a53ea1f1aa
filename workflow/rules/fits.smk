# Stage: per-animal Hill-type fits of thesis section 3.3 (issue 4), with bootstrap intervals.
# Output contract: results/fits/{animal}/parameters.tsv (parameter, value, unit, ci_low, ci_high),
# quality.tsv (curve, status, reason, n_points, r2); read with insectmodel.fitting.load_parameters.
# Beside it (issue 13) the corrected estimators: parameters_corrected.tsv (same columns) and corrections.tsv;
# fits.estimator picks the table chapters 4 and 5 read (FIT_PARAMETERS; default thesis = parameters.tsv).

FIT_PARAMETERS = {"thesis": "parameters.tsv", "corrected": "parameters_corrected.tsv"}[
    config["fits"].get("estimator", "thesis")
]


# a checkpoint: whether a parameter failed decides the inputs of the chapter-5 jobs (common.smk)
checkpoint fit_animal:
    input:
        points=RESULTS / "extraction" / "{animal}" / "points.tsv",
        status=RESULTS / "validation" / "{animal}.status.json",
    output:
        parameters=RESULTS / "fits" / "{animal}" / "parameters.tsv",
        quality=RESULTS / "fits" / "{animal}" / "quality.tsv",
        intermediate=RESULTS / "fits" / "{animal}" / "intermediate.tsv",
    log:
        "logs/fits/{animal}.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("fit_animal.py"),  # its library code (common.smk)
        outdir=lambda wc: str(RESULTS / "fits" / wc.animal),
    script:
        "../scripts/fit_animal.py"


rule fit_animal_corrected:
    input:
        points=RESULTS / "extraction" / "{animal}" / "points.tsv",
        fatigue=RESULTS / "extraction" / "{animal}" / "fatigue.tsv",
        status=RESULTS / "validation" / "{animal}.status.json",
        manifest=MANIFEST,
    output:
        parameters=RESULTS / "fits" / "{animal}" / "parameters_corrected.tsv",
        corrections=RESULTS / "fits" / "{animal}" / "corrections.tsv",
    log:
        "logs/fits/{animal}_corrected.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("fit_animal_corrected.py"),  # its library code (common.smk)
        folder=lambda wc: str(RAW / wc.animal),
        outdir=lambda wc: str(RESULTS / "fits" / wc.animal),
    script:
        "../scripts/fit_animal_corrected.py"


ALL_TARGETS.append(per_valid_animal(str(RESULTS / "fits" / "{animal}" / "parameters.tsv")))
ALL_TARGETS.append(per_valid_animal(str(RESULTS / "fits" / "{animal}" / "parameters_corrected.tsv")))
