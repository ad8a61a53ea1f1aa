# Stage: Chapter 2 stepping simulations in MuJoCo (issue 6). Library: insectmodel.stepping.
# Per condition: run table, transitions, Fig 2.2-2.5, state-sequence table 2.6/2.8/2.10/2.12, video.
# Pooled: Table 2.1 read back from the compiled model, stepping summary (incl. dt/2 and dt/4 checks), robustness.

STEP = config["stepping"]
STEP_CONDITIONS = list(STEP["conditions"])
STEP_FIG = {
    "middle_sideways": "fig_2_2",
    "middle_forward": "fig_2_3",
    "front_forward": "fig_2_4",
    "hind_forward": "fig_2_5",
}
STEP_TABLE = {
    "middle_sideways": "table_2_6",
    "middle_forward": "table_2_8",
    "front_forward": "table_2_10",
    "hind_forward": "table_2_12",
}
STEP_DIR = RESULTS / "stepping"
# stepping.model overrides keys of src/insectmodel/data/stepping_model.yaml, which the config schema cannot
# list: checked here, so that a misspelt key is an error naming it before any job starts
from insectmodel.stepping.model_params import model_params as _stepping_model_params

_stepping_model_params(STEP["model"])


wildcard_constraints:
    condition="middle_sideways|middle_forward|front_forward|hind_forward",


rule stepping_run:
    output:
        run=STEP_DIR / "{condition}" / "run.tsv",
        transitions=STEP_DIR / "{condition}" / "transitions.tsv",
        info=STEP_DIR / "{condition}" / "run_info.json",
    log:
        "logs/stepping/{condition}_run.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("stepping_run.py"),  # its library code (common.smk)
        section=STEP,
        dt_divisor=1,
    script:
        "../scripts/stepping_run.py"


rule stepping_run_half_dt:
    output:
        transitions=STEP_DIR / "{condition}" / "half_dt_transitions.tsv",
        info=STEP_DIR / "{condition}" / "half_dt_run_info.json",
    log:
        "logs/stepping/{condition}_run_half_dt.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("stepping_run.py"),  # its library code (common.smk)
        section=STEP,
        dt_divisor=2,
    script:
        "../scripts/stepping_run.py"


rule stepping_run_quarter_dt:
    output:
        transitions=STEP_DIR / "{condition}" / "quarter_dt_transitions.tsv",
        info=STEP_DIR / "{condition}" / "quarter_dt_run_info.json",
    log:
        "logs/stepping/{condition}_run_quarter_dt.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("stepping_run.py"),  # its library code (common.smk)
        section=STEP,
        dt_divisor=4,
    script:
        "../scripts/stepping_run.py"


STEP_COND_OF_FIG = {f: c for c, f in STEP_FIG.items()}
STEP_COND_OF_TABLE = {t: c for c, t in STEP_TABLE.items()}


rule stepping_figure:
    input:
        lambda wc: str(STEP_DIR / STEP_COND_OF_FIG[wc.fig] / "run.tsv"),
    output:
        report(
            RESULTS / "figures" / "{fig}.png",
            caption="../report/stepping_figure.rst",
            category="Chapter 2",
            subcategory="Stepping kinematics",
        ),
        svg=RESULTS / "figures" / "{fig}.svg",
    log:
        "logs/stepping/{fig}.log",
    wildcard_constraints:
        fig="fig_2_[2-5]",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("stepping_figure.py"),  # its library code (common.smk)
        section=STEP,
        condition=lambda wc: STEP_COND_OF_FIG[wc.fig],
    script:
        "../scripts/stepping_figure.py"


rule stepping_state_table:
    input:
        lambda wc: str(STEP_DIR / STEP_COND_OF_TABLE[wc.table] / "transitions.tsv"),
    output:
        report(
            RESULTS / "tables" / "{table}.tsv",
            caption="../report/stepping_state_table.rst",
            category="Chapter 2",
            subcategory="State sequences",
        ),
    log:
        "logs/stepping/{table}.log",
    wildcard_constraints:
        table="table_2_(6|8|10|12)",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("stepping_state_table.py"),  # its library code (common.smk)
        condition=lambda wc: STEP_COND_OF_TABLE[wc.table],
    script:
        "../scripts/stepping_state_table.py"


rule stepping_table_2_1:
    output:
        report(
            RESULTS / "tables" / "table_2_1.tsv",
            caption="../report/table_2_1.rst",
            category="Chapter 2",
            subcategory="Body model",
        ),
    log:
        "logs/stepping/table_2_1.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("stepping_table_2_1.py"),  # its library code (common.smk)
        section=STEP,
    script:
        "../scripts/stepping_table_2_1.py"


rule stepping_summary:
    input:
        transitions=expand(STEP_DIR / "{condition}" / "transitions.tsv", condition=STEP_CONDITIONS),
        half_dt=expand(STEP_DIR / "{condition}" / "half_dt_transitions.tsv", condition=STEP_CONDITIONS),
        # the dt/4 convergence runs cost 4x the production runs: opt-in (stepping.quarter_dt_check, issue 16)
        quarter_dt=(
            expand(STEP_DIR / "{condition}" / "quarter_dt_transitions.tsv", condition=STEP_CONDITIONS)
            if STEP.get("quarter_dt_check", False)
            else []
        ),
    output:
        report(
            RESULTS / "tables" / "stepping_summary.tsv",
            caption="../report/stepping_summary.rst",
            category="Chapter 2",
            subcategory="Stepping summary",
        ),
    log:
        "logs/stepping/summary.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("stepping_summary.py"),  # its library code (common.smk)
        section=STEP,
        conditions=STEP_CONDITIONS,
    script:
        "../scripts/stepping_summary.py"


rule stepping_robustness:
    output:
        table=report(
            RESULTS / "tables" / "stepping_robustness.tsv",
            caption="../report/stepping_robustness.rst",
            category="Chapter 2",
            subcategory="Robustness",
        ),
        tolerance=RESULTS / "tables" / "stepping_robustness_tolerance.tsv",
        figure=report(
            RESULTS / "figures" / "stepping_robustness.png",
            caption="../report/stepping_robustness.rst",
            category="Chapter 2",
            subcategory="Robustness",
        ),
        figure_svg=RESULTS / "figures" / "stepping_robustness.svg",
    log:
        "logs/stepping/robustness.log",
    # the longest jobs of the run, needing nothing else: started first, so that they do not run alone at the end
    priority: 10
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=5,
    params:
        code=code_version("stepping_robustness.py"),  # its library code (common.smk)
        section=STEP,
    script:
        "../scripts/stepping_robustness.py"


rule stepping_working_point:
    output:
        oat=RESULTS / "tables" / "stepping_working_point.tsv",
        map=RESULTS / "tables" / "stepping_working_point_map.tsv",
        summary=report(
            RESULTS / "tables" / "stepping_working_point_summary.tsv",
            caption="../report/stepping_working_point.rst",
            category="Chapter 2",
            subcategory="Working point",
        ),
        figure=report(
            RESULTS / "figures" / "stepping_working_point.png",
            caption="../report/stepping_working_point.rst",
            category="Chapter 2",
            subcategory="Working point",
        ),
    log:
        "logs/stepping/working_point.log",
    # the longest jobs of the run, needing nothing else: started first, so that they do not run alone at the end
    priority: 10
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: job logs (resources: line), docs/development.md
        runtime=11,
    params:
        code=code_version("stepping_working_point.py"),  # its library code (common.smk)
        section=STEP,
    script:
        "../scripts/stepping_working_point.py"


rule stepping_video:
    output:
        report(
            STEP_DIR / "{condition}" / "video.mp4",
            caption="../report/stepping_video.rst",
            category="Chapter 2",
            subcategory="Videos",
        ),
    log:
        "logs/stepping/{condition}_video.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("stepping_video.py"),  # its library code (common.smk)
        section=STEP,
    script:
        "../scripts/stepping_video.py"


ALL_TARGETS.append(str(RESULTS / "tables" / "table_2_1.tsv"))
ALL_TARGETS.append(str(RESULTS / "tables" / "stepping_summary.tsv"))
ALL_TARGETS.append(str(RESULTS / "tables" / "stepping_robustness.tsv"))
ALL_TARGETS.append(str(RESULTS / "figures" / "stepping_robustness.png"))
ALL_TARGETS.append(str(RESULTS / "figures" / "stepping_working_point.png"))
for _c in STEP_CONDITIONS:
    ALL_TARGETS.append(str(RESULTS / "figures" / f"{STEP_FIG[_c]}.png"))
    ALL_TARGETS.append(str(RESULTS / "tables" / f"{STEP_TABLE[_c]}.tsv"))
    ALL_TARGETS.append(str(STEP_DIR / _c / "video.mp4"))
