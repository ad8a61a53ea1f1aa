# Stage: printed numbers of the thesis's text that no table holds (issue 13): the t-test p ranges of
# 5.3.2.2, the Fig 5.5 per-trace errors, the Fig 5.6 group values, the "about 40 %" of 5.4.5, the Fig 5.10
# deltas and the sign of the Fig 4.7 power law. Library: insectmodel.simulation.printed. The report
# compares each table with its thesis_reference.yaml item (registry, compare="keyed").
PRINTED = {
    "ttests": RESULTS / "tables" / "activation_ttests_5_3_2_2.tsv",
    "fig_5_5": RESULTS / "tables" / "errors_fig_5_5.tsv",
    "fig_5_6": RESULTS / "tables" / "groups_fig_5_6.tsv",
    "improvement": RESULTS / "tables" / "configuration_improvement.tsv",
    "fig_5_10": RESULTS / "tables" / "deltas_fig_5_10.tsv",
}


rule chapter_5_printed_numbers:
    input:
        nrmsd=per_simulation_animal(str(RESULTS / "simulation" / "{animal}" / "nrmsd.tsv")),
        ttests=RESULTS / "tables" / "activation_ttests.tsv",
        configurations=RESULTS / "tables" / "configurations.tsv",
        table_5_1=RESULTS / "tables" / "table_5_1.tsv",
    output:
        **{k: str(v) for k, v in PRINTED.items()},
    log:
        "logs/printed_numbers/chapter_5.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    params:
        code=code_version("chapter_5_printed_numbers.py"),  # its library code (common.smk)
    script:
        "../scripts/chapter_5_printed_numbers.py"


rule power_law_fig_4_7:
    input:
        table_4_1=RESULTS / "tables" / "table_4_1.tsv",
    output:
        RESULTS / "tables" / "power_law_fig_4_7.tsv",
    log:
        "logs/printed_numbers/fig_4_7.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=300,
        runtime=1,
    params:
        code=code_version("power_law_fig_4_7.py"),  # its library code (common.smk)
    script:
        "../scripts/power_law_fig_4_7.py"


ALL_TARGETS.append(str(PRINTED["ttests"]))
ALL_TARGETS.append(str(RESULTS / "tables" / "power_law_fig_4_7.tsv"))
