"""Rule power_law_fig_4_7: k1 = a k2^b over the recovered Table 4.1 (insectmodel.simulation.printed)."""
import pandas as pd

from insectmodel.logs import script_logging
from insectmodel.population.tables import FOLD_LABEL, write_table
from insectmodel.simulation.printed import k1_k2_power_law

with script_logging(snakemake.log[0]) as log:
    t = pd.read_csv(snakemake.input.table_4_1, sep="\t")
    t = t[t["animal"] != FOLD_LABEL]  # the fold-variation row is not an animal
    write_table(k1_k2_power_law(t), snakemake.output[0])
    log.info("Fig 4.7 power law over %d animals", len(t))
