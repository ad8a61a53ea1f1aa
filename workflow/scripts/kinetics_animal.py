"""Rule kinetics_animal: results/kinetics/<id>/kinetics.tsv."""
import json

from insectmodel.logs import script_logging
from insectmodel.timing import animal_kinetics, write_kinetics

with script_logging(snakemake.log[0]) as log:
    status = json.loads(open(snakemake.input.status).read())
    table = animal_kinetics(snakemake.params.folder, rejected_trials=status["rejected_trials"])
    write_kinetics(table, snakemake.output.table)
    failed = table[table["note"] != ""]
    for _, r in failed.iterrows():
        log.info("%s %s (%s): %s", r["trial_id"], r["method"], r["protocol"], r["note"])
    log.info("wrote %s (%d rows, %d without a timing)", snakemake.output.table, len(table), len(failed))
