"""Rule recovery_table: recovered vs ideal-fit vs input parameters of the synthetic animals."""
from pathlib import Path

import yaml

from insectmodel.logs import script_logging
from insectmodel.population import tables as T

with script_logging(snakemake.log[0]) as log:
    rec = T.read_parameter_tables({Path(p).parent.name: p for p in snakemake.input.recovered})
    ideal = T.read_parameter_tables({Path(p).parent.name: p for p in snakemake.input.ideal})
    corrected = T.read_parameter_tables({Path(p).parent.name: p for p in snakemake.input.corrected})
    truth = {}
    for p in snakemake.input.truth:
        gt = yaml.safe_load(Path(p).read_text())
        truth[Path(p).stem] = gt["input"]["hill"]
    table = T.recovery_table(rec, ideal, truth, corrected)
    T.write_table(table, snakemake.output.table)
    summary = T.recovery_summary(table) if len(table) else table
    T.write_table(summary, snakemake.output.summary)
    m = T.parameter_matrix(rec)
    sp = T.spearman_pairs(m) if len(m) >= 3 else m
    T.write_table(sp, snakemake.output.spearman)
    log.info("recovery summary:\n%s", summary.to_string())
