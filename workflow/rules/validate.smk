# Stage 0: validate every animal folder before any analysis reads it.


checkpoint validate_animal:
    input:
        animal_raw_files,
    output:
        table=RESULTS / "validation" / "{animal}.tsv",
        status=RESULTS / "validation" / "{animal}.status.json",
        # every raw file's path, size and sha256: the one input of the animal's later jobs (common.smk)
        manifest=MANIFEST,
    log:
        "logs/validate/{animal}.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("validate_animal.py"),  # its library code (common.smk)
        folder=lambda wc: str(RAW / wc.animal),
    script:
        "../scripts/validate_animal.py"


rule validation_summary:
    input:
        expand(RESULTS / "validation" / "{animal}.status.json", animal=ANIMALS),
    output:
        RESULTS / "validation" / "summary.tsv",
    log:
        "logs/validate/summary.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("validation_summary.py"),  # its library code (common.smk)
        # folders that cannot be animals (names outside the allowed pattern, symlinks): listed, never run
        rejected=REJECTED_FOLDERS,
    script:
        "../scripts/validation_summary.py"
