"""Rule population_study_summary: pooled power, spread and NRMSD order of the population study; the figure."""
from pathlib import Path

import pandas as pd

from insectmodel.logs import script_logging
from insectmodel.population.study_jobs import protocol_table, summarise

with script_logging(snakemake.log[0]) as log:
    psd = Path(snakemake.params.psd)
    animals = list(snakemake.params.animals)
    reps = {}
    for r in snakemake.params.replicates:
        d = psd / f"rep_{r}"
        reps[int(r)] = {"animals": animals,
                        "parameters": {a: d / "fits" / a / "parameters.tsv" for a in animals},
                        "status": {a: d / "fits" / a / "status.json" for a in animals},
                        "nrmsd": {a: d / "chapter_5" / a / "nrmsd.tsv" for a in animals},
                        "ch5_status": {a: d / "chapter_5" / a / "status.json" for a in animals}}
    proto = protocol_table(dict(snakemake.params.protocol))
    proto.to_csv(snakemake.output.protocol, sep="\t", index=False, lineterminator="\n")
    res = summarise(snakemake.input.model, snakemake.input.pairs, reps, list(snakemake.params.sizes),
                    {k: snakemake.output[k] for k in snakemake.output.keys()},
                    protocol_note=str(dict(snakemake.params.protocol).get("note", "")))
    a = res["animals"]
    log.info("%d synthetic animals, %d fitted, %d with chapter-5 models", len(a), int(a["fitted"].sum()),
             int(a["chapter_5"].sum()))
