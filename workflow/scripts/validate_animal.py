"""Rule validate_animal: validate one animal folder. Never fails: bad data, a crash or a hang of the
validation become findings of an invalid animal in the table and the status file."""
import json
import traceback
from pathlib import Path

from insectmodel.logs import script_logging

with script_logging(snakemake.log[0]) as log:
    from insectmodel.rawdata import raw_file_manifest

    # the animal's one raw-data input for every later job (workflow/rules/common.smk, MANIFEST)
    Path(snakemake.output.manifest).write_text(raw_file_manifest(snakemake.params.folder))
    try:
        from insectmodel.validation import ValidationSettings, validate_animal_guarded, write_outputs

        settings = ValidationSettings.from_config(snakemake.config["validation"])
        result = validate_animal_guarded(snakemake.params.folder, settings)
        write_outputs(result, snakemake.output.table, snakemake.output.status)
        log.info("%s: valid=%s, %d rejected trial(s)", result.animal, result.valid, len(result.rejected_trials))
    except Exception as exc:  # last resort: record the failure as the animal's verdict
        log.error("validation failed: %s", traceback.format_exc())
        animal = Path(snakemake.params.folder).name
        msg = f"validation could not run: {type(exc).__name__}: {exc}"
        Path(snakemake.output.table).write_text(
            "animal\tseverity\tcheck\tfile\twhere\ttrial_id\tmessage\n"
            f"{animal}\terror\tinternal\t{snakemake.params.folder}\t\t\t{msg}\n")
        Path(snakemake.output.status).write_text(json.dumps(
            {"animal": animal, "valid": False, "n_trials": 0, "n_errors": 1, "n_warnings": 0, "rejected_trials": [],
             "sufficient": {}, "reasons": [msg]}, indent=2, sort_keys=True) + "\n")
