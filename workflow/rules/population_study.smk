# Opt-in target `snakemake population_study` (issue 17; docs/population-study.md): how many animals does the
# thesis's design need? A population model of the fitted animals (log-normal marginals, Gaussian copula of their
# rank correlations) -> per replicate one drawn population of N_max synthetic animals -> each animal through the
# virtual lab (raw recordings) and the analysis of chapters 3-5, which reads only those recordings -> pooled:
# Spearman detection power per N (nested subsamples: the first N animals), parameter spread, NRMSD order of the
# four configurations. Not part of the default target. Size: config population_study (scale default | full;
# profiles/slurm selects full). Per-animal rules are grouped for the cluster in profiles/slurm/config.yaml.
include: "population_study_helpers.smk"


rule population_study_model:
    """Population model of the fitted animals (results/fits/<animal>/parameters.tsv)."""
    input:
        parameters=per_valid_animal(str(RESULTS / "fits" / "{animal}" / "parameters.tsv")),
    output:
        model=PSD / "model.json",
        marginals=PSD / "summary" / "model_marginals.tsv",
        pairs=PSD / "summary" / "model_pairs.tsv",
    log:
        "logs/population_study/model.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        code=code_version("population_study_model.py"),  # its library code (common.smk)
        pairs=POP["pairs"],
        true_min_abs_rho=POP["true_min_abs_rho"],
        null_max_abs_rho=POP["null_max_abs_rho"],
    script:
        "../scripts/population_study_model.py"


rule population_study_draw:
    """One replicate's synthetic population (the generator's ground truth: only the virtual lab reads it)."""
    input:
        model=PSD / "model.json",
    output:
        population=PSD / "rep_{rep}" / "ground_truth" / "population.tsv",
    log:
        "logs/population_study/draw_{rep}.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        code=code_version("population_study_draw.py"),  # its library code (common.smk)
        n=POP["n_max"],
        seed=lambda wc: replicate_seed(POP["seed"], int(wc.rep)),
    script:
        "../scripts/population_study_draw.py"


rule population_study_virtual_lab:
    """The virtual lab's session of one synthetic animal: its raw recordings."""
    input:
        population=PSD / "rep_{rep}" / "ground_truth" / "population.tsv",
        settings=POP["virtual_lab_settings"],
    output:
        directory(PSD / "rep_{rep}" / "raw_data" / "{animal}"),
    log:
        "logs/population_study/{rep}/virtual_lab_{animal}.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=800,
        runtime=5,
    params:
        code=code_version("population_study_virtual_lab.py"),  # its library code (common.smk)
        code_sha256=VL_CODE_SHA256,
    script:
        "../scripts/population_study_virtual_lab.py"


rule population_study_fit:
    """Validation, extraction and fits of one synthetic animal from its raw recordings only."""
    input:
        raw=PSD / "rep_{rep}" / "raw_data" / "{animal}",
    output:
        validation=PSD / "rep_{rep}" / "validation" / "{animal}.tsv",
        validation_status=PSD / "rep_{rep}" / "validation" / "{animal}.status.json",
        points=PSD / "rep_{rep}" / "fits" / "{animal}" / "points.tsv",
        parameters=PSD / "rep_{rep}" / "fits" / "{animal}" / "parameters.tsv",
        quality=PSD / "rep_{rep}" / "fits" / "{animal}" / "quality.tsv",
        status=PSD / "rep_{rep}" / "fits" / "{animal}" / "status.json",
    log:
        "logs/population_study/{rep}/fit_{animal}.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=600,
        runtime=5,
    params:
        code=code_version("population_study_fit.py"),  # its library code (common.smk)
    script:
        "../scripts/population_study_fit.py"


rule population_study_gather_fits:
    """Pooled per replicate: every animal's fitted parameters and status in one table (animal order)."""
    input:
        params=_pop_per_animal(PSD / "rep_{rep}" / "fits" / "{a}" / "parameters.tsv"),
        status=_pop_per_animal(PSD / "rep_{rep}" / "fits" / "{a}" / "status.json"),
    output:
        fits=PSD / "rep_{rep}" / "fits.tsv",
    log:
        "logs/population_study/{rep}/gather_fits.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        code=code_version("population_study_gather_fits.py"),  # its library code (common.smk)
        animals=POP_ANIMALS,
    script:
        "../scripts/population_study_gather_fits.py"


rule population_study_activation:
    """Chapter-5 activation dynamics of one synthetic animal."""
    input:
        raw=PSD / "rep_{rep}" / "raw_data" / "{animal}",
        validation_status=PSD / "rep_{rep}" / "validation" / "{animal}.status.json",
        fits=PSD / "rep_{rep}" / "fits.tsv",
    output:
        trials=PSD / "rep_{rep}" / "chapter_5" / "{animal}" / "activation_trials.tsv",
        paradigms=PSD / "rep_{rep}" / "chapter_5" / "{animal}" / "activation_paradigms.tsv",
        status=PSD / "rep_{rep}" / "chapter_5" / "{animal}" / "status.json",
    log:
        "logs/population_study/{rep}/activation_{animal}.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        code=code_version("population_study_activation.py"),  # its library code (common.smk)
        rep_dir=_pop_rep,
    script:
        "../scripts/population_study_activation.py"


rule population_study_gather_activation:
    """Pooled per replicate: every animal's chapter-5 activation dynamics (IM_all, IT_phys) in one table."""
    input:
        paradigms=_pop_per_animal(PSD / "rep_{rep}" / "chapter_5" / "{a}" / "activation_paradigms.tsv"),
        status=_pop_per_animal(PSD / "rep_{rep}" / "chapter_5" / "{a}" / "status.json"),
    output:
        activation=PSD / "rep_{rep}" / "activation.tsv",
    log:
        "logs/population_study/{rep}/gather_activation.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        code=code_version("population_study_gather_activation.py"),  # its library code (common.smk)
        animals=POP_ANIMALS,
    script:
        "../scripts/population_study_gather_activation.py"


rule population_study_models:
    """One synthetic animal in the four chapter-5 configurations, for every N it belongs to."""
    input:
        raw=PSD / "rep_{rep}" / "raw_data" / "{animal}",
        fits=PSD / "rep_{rep}" / "fits.tsv",
        activation=PSD / "rep_{rep}" / "activation.tsv",
    output:
        nrmsd=PSD / "rep_{rep}" / "chapter_5" / "{animal}" / "nrmsd.tsv",
    log:
        "logs/population_study/{rep}/models_{animal}.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=800,
        runtime=5,
    params:
        code=code_version("population_study_models.py"),  # its library code (common.smk)
        sizes=POP["sizes"],
        rep_dir=_pop_rep,
    script:
        "../scripts/population_study_models.py"


rule population_study_summary:
    """Pooled: detection power per N, parameter spread, NRMSD order, the power figure."""
    input:
        model=PSD / "model.json",
        pairs=PSD / "summary" / "model_pairs.tsv",
        fits=expand(PSD / "rep_{rep}" / "fits.tsv", rep=POP_REPLICATES),
        activation=expand(PSD / "rep_{rep}" / "activation.tsv", rep=POP_REPLICATES),
        nrmsd=_pop_all(PSD / "rep_{rep}" / "chapter_5" / "{a}" / "nrmsd.tsv"),
    output:
        **POP_SUMMARY,
        figure=report(
            str(PSD / "summary" / "power.png"), caption="../report/population_study.rst", category="Population study"
        ),
        figure_svg=str(PSD / "summary" / "power.svg"),
    log:
        "logs/population_study/summary.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=600,
        runtime=5,
    params:
        code=code_version("population_study_summary.py"),  # its library code (common.smk)
        replicates=POP_REPLICATES,
        animals=POP_ANIMALS,
        sizes=POP["sizes"],
        psd=lambda wc, input: str(Path(input.model).parent),
        protocol={k: v for k, v in POP.items()},
    script:
        "../scripts/population_study_summary.py"


rule population_study:
    """Opt-in target: the population study's pooled outputs and the HTML report that shows them."""
    input:
        **POP_SUMMARY,
        figure=PSD / "summary" / "power.png",
        index=REPORTS / "index.html",
