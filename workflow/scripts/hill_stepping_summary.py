"""Rule hill_stepping_summary: tables and figures of the muscle-driven stepping (issue 15)."""
from insectmodel.logs import script_logging
from insectmodel.stepping import hill_figures, hill_pipeline

with script_logging(snakemake.log[0]) as log:
    i, o = snakemake.input, snakemake.output
    main, tol = hill_pipeline.summarize(snakemake.config, list(i.runs) + [i.population], i.linear_runs,
                                        list(i.robustness), i.linear_robustness, dict(o))
    pats = {}
    for a, f in zip(snakemake.params.pattern_animals, i.patterns):
        pats.setdefault(a, []).append(f)
    hill_pipeline.write_tsv(hill_pipeline.motor_rates(pats), o.motor_rates)
    hill_figures.write_figures(snakemake.config, main, tol, dict(zip(snakemake.params.animals, i.trajectory)),
                               i.linear_trajectory, o.kinematics, o.period_robustness)
