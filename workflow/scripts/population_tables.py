"""Rule population_tables: Table 4.1, R^2 summary, Spearman (45 pairs), weak correlations, animal list."""
import json
from pathlib import Path

import pandas as pd

from insectmodel.logs import script_logging
from insectmodel.population import tables as T


def animal_of(path):
    return Path(path).parent.name


with script_logging(snakemake.log[0]) as log:
    params = T.read_parameter_tables({animal_of(p): p for p in snakemake.input.parameters})
    quality = {animal_of(p): pd.read_csv(p, sep="\t") for p in snakemake.input.quality}
    m = T.parameter_matrix(params)
    T.write_table(T.table_4_1(m), snakemake.output.table_4_1)
    T.write_table(T.r2_summary(quality), snakemake.output.r2)
    sp = T.spearman_pairs(m)
    T.write_table(sp, snakemake.output.spearman)
    T.write_table(T.spearman_alpha_table(), snakemake.output.alpha)
    T.write_table(T.chapter_4_ranges(m), snakemake.output.ranges)
    T.write_table(T.fig_3_12_r2(quality, snakemake.params.example_animal), snakemake.output.fig_3_12_r2)
    T.write_table(T.weak_correlations(m), snakemake.output.weak)
    rows = []
    summaries = {animal_of(p): json.loads(Path(p).read_text()) for p in snakemake.input.extraction}
    for a in snakemake.params.all_animals:
        s = summaries.get(a)
        rows.append(dict(animal=a, included=s is not None,
                         reason="" if s is not None else "failed validation (see results/validation)",
                         fatigue_flagged=bool(s["fatigue_flagged"]) if s else False,
                         fatigue_min_fraction=s["fatigue_min_fraction"] if s else float("nan")))
    T.write_table(pd.DataFrame(rows), snakemake.output.animals)
    log.info("animals: %s", ", ".join(sorted(params)))
    log.info("significant pairs: %s", ", ".join(f"{r.parameter_a}-{r.parameter_b}" for r in sp[sp.significant].itertuples()))
