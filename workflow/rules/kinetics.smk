# Stage: twitch and tetanus kinetics per animal (issue 12; insectmodel.timing): time to peak, rise and
# relaxation set points of every isometric twitch and train at rest length, interpolated and
# workloopR-compatible. Shown on the animal's report page (registry ANIMAL_SECTIONS "kinetics").


rule kinetics_animal:
    input:
        manifest=MANIFEST,
        status=RESULTS / "validation" / "{animal}.status.json",
    output:
        table=RESULTS / "kinetics" / "{animal}" / "kinetics.tsv",
    log:
        "logs/kinetics/{animal}.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: job logs (resources: line), docs/development.md
        runtime=2,
    params:
        code=code_version("kinetics_animal.py"),  # its library code (common.smk)
        folder=lambda wc: str(RAW / wc.animal),
    script:
        "../scripts/kinetics_animal.py"


ALL_TARGETS.append(per_valid_animal(str(RESULTS / "kinetics" / "{animal}" / "kinetics.tsv")))
