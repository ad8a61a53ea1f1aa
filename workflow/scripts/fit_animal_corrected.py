"""Rule fit_animal_corrected: the corrected estimators of one animal (issue 13) beside the thesis's fit."""
from insectmodel.extraction.settings import ExtractionSettings
from insectmodel.fitting import FitSettings, read_points
from insectmodel.fitting.corrected import CorrectionSettings, fit_animal_corrected, write_corrected
from insectmodel.logs import script_logging

import pandas as pd

with script_logging(snakemake.log[0]) as log:
    cfg = snakemake.config
    fit, corrections = fit_animal_corrected(
        read_points(snakemake.input.points), pd.read_csv(snakemake.input.fatigue, sep="\t"), snakemake.params.folder,
        snakemake.wildcards.animal, FitSettings.from_config(cfg["fits"]),
        ExtractionSettings.from_config(cfg["extraction"]), CorrectionSettings.from_config(cfg["fits"].get("corrected")),
        snakemake.input.status)
    write_corrected(fit, corrections, snakemake.params.outdir)
    for r in corrections[corrections["item"].isin(["fatigue_phi", "fatigue_phi_se", "k3_recoil", "k3_recoil_sd",
                                                   "note"])].itertuples():
        log.info("%-16s %-10.6g %s", r.item, r.value, r.note)
