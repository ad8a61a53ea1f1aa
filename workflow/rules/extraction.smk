# Stage: curve extraction from raw traces + trial sheet (issue 4, thesis section 3.2.4).
# Per animal; waits for the animal's validation verdict (and skips the trials it rejected).

EXTRACTION_PLOTS = ["passive", "force_activation", "force_length", "quick_release", "fatigue"]


rule extract_animal:
    input:
        manifest=MANIFEST,
        status=RESULTS / "validation" / "{animal}.status.json",
    output:
        points=RESULTS / "extraction" / "{animal}" / "points.tsv",
        fatigue=RESULTS / "extraction" / "{animal}" / "fatigue.tsv",
        summary=RESULTS / "extraction" / "{animal}" / "summary.json",
        plots=[str(RESULTS / "extraction" / "{animal}" / f"{p}.png") for p in EXTRACTION_PLOTS],
        vector=[str(RESULTS / "extraction" / "{animal}" / f"{p}.svg") for p in EXTRACTION_PLOTS],
    log:
        "logs/extraction/{animal}.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("extract_animal.py"),  # its library code (common.smk)
        folder=lambda wc: str(RAW / wc.animal),
        outdir=lambda wc: str(RESULTS / "extraction" / wc.animal),
    script:
        "../scripts/extract_animal.py"


ALL_TARGETS.append(per_valid_animal(str(RESULTS / "extraction" / "{animal}" / "points.tsv")))
