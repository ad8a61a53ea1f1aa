# Stage: per-animal Hill-type fits of thesis section 3.3 (issue 4), with bootstrap intervals.
# Output contract: results/fits/{animal}/parameters.tsv (parameter, value, unit, ci_low, ci_high),
# quality.tsv (curve, status, reason, n_points, r2); read with insectmodel.fitting.load_parameters.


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
    benchmark:
        "logs/benchmark/fit_animal/{animal}.tsv"
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/job_resources.py, docs/development.md
        runtime=2,
    params:
        outdir=lambda wc: str(RESULTS / "fits" / wc.animal),
    script:
        "../scripts/fit_animal.py"


ALL_TARGETS.append(per_valid_animal(str(RESULTS / "fits" / "{animal}" / "parameters.tsv")))
