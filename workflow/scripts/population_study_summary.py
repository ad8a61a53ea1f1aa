"""Rule population_study_summary: pooled power, spread and NRMSD order of the population study; the figure."""
from pathlib import Path

from insectmodel.logs import script_logging
from insectmodel.population.study_jobs import protocol_table, summarise

with script_logging(snakemake.log[0]) as log:
    psd = Path(snakemake.params.psd)
    animals = list(snakemake.params.animals)
    reps = {int(r): {"fits": psd / f"rep_{r}" / "fits.tsv", "activation": psd / f"rep_{r}" / "activation.tsv",
                     "nrmsd": [psd / f"rep_{r}" / "chapter_5" / a / "nrmsd.tsv" for a in animals]}
            for r in snakemake.params.replicates}
    protocol = dict(snakemake.params.protocol)
    protocol_table(protocol).to_csv(snakemake.output.protocol, sep="\t", index=False, lineterminator="\n")
    res = summarise(snakemake.input.model, snakemake.input.pairs, reps, list(snakemake.params.sizes),
                    {k: snakemake.output[k] for k in snakemake.output.keys()}, protocol_note=str(protocol.get("note", "")))
    a = res["animals"]
    log.info("%d synthetic animals, %d fitted, %d with chapter-5 models", len(a), int(a["fitted"].sum()),
             int(a["chapter_5"].sum()))
