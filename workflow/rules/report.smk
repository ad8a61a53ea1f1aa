# Stage: reports (issue 7). HTML pages of the reproduction built from whatever the other stages produce:
# reports/index.html and reports/animals/<id>.html. Input functions in report_helpers.smk.
# The pages are not report() items themselves: Snakemake's report embeds single files, and the pages
# need their copied figures next to them; the schematics (and every stage's figures) are report() items.


include: "report_helpers.smk"


rule report_schematics:
    output:
        **{
            key: report(
                str(RESULTS / "figures" / f"{key}.png"),
                caption=f"../report/{key}.rst",
                category=f"Chapter {report_registry.item_of_output(f'figures/{key}.png').chapter}",
                subcategory="Schematics",
            )
            for key in REPORT_SCHEMATICS
        },
        **{f"{key}_svg": str(RESULTS / "figures" / f"{key}.svg") for key in REPORT_SCHEMATICS},
    log:
        "logs/report/schematics.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("report_schematics.py"),  # its library code (common.smk)
    script:
        "../scripts/report_schematics.py"


rule report_animal_traces:
    input:
        MANIFEST,
    output:
        directory(RESULTS / "report" / "{animal}" / "raw_traces"),
    log:
        "logs/report/{animal}_traces.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("report_animal_traces.py"),  # its library code (common.smk)
        folder=lambda wc: str(RAW / wc.animal),
    script:
        "../scripts/report_animal_traces.py"


rule report_animal_page:
    input:
        stage=report_animal_inputs,
        traces=RESULTS / "report" / "{animal}" / "raw_traces",
    output:
        page=REPORTS / "animals" / "{animal}.html",
        assets=directory(REPORTS / "animals" / "{animal}_files"),
    log:
        "logs/report/{animal}_page.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("report_animal_page.py"),  # its library code (common.smk)
        raw=lambda wc: str(RAW),
        results=lambda wc: str(RESULTS),
    script:
        "../scripts/report_animal_page.py"


rule report_index:
    input:
        registered=report_index_inputs,
        other=report_other_inputs,
        pages=expand(REPORTS / "animals" / "{animal}.html", animal=ANIMALS),
        summary=RESULTS / "validation" / "summary.tsv",
        population_study=report_population_study_inputs,
    output:
        index=REPORTS / "index.html",
        assets=directory(REPORTS / "assets"),
    log:
        "logs/report/index.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("report_index.py"),  # its library code (common.smk)
        raw=lambda wc: str(RAW),
        results=lambda wc: str(RESULTS),
        animals=ANIMALS,
        produced=report_produced_keys,
        settings=config.get("report", {}),
        population_study=report_population_study_present,
    script:
        "../scripts/report_index.py"


ALL_TARGETS.append(str(REPORTS / "index.html"))
