"""Rule chapter_5_printed_numbers: the chapter-5 numbers printed in the text (insectmodel.simulation.printed)."""
import pandas as pd

from insectmodel import reference
from insectmodel.logs import script_logging
from insectmodel.population.tables import write_table
from insectmodel.simulation import printed as P

with script_logging(snakemake.log[0]) as log:
    err = pd.concat([pd.read_csv(p, sep="\t") for p in snakemake.input.nrmsd], ignore_index=True)
    tt = pd.read_csv(snakemake.input.ttests, sep="\t")
    conf = pd.read_csv(snakemake.input.configurations, sep="\t")
    t51 = pd.read_csv(snakemake.input.table_5_1, sep="\t")
    ch5 = reference.item("simulation_chapter_5")
    ref55 = reference.item("errors_fig_5_5")
    write_table(P.activation_ttests(tt), snakemake.output.ttests)
    e55 = P.errors_fig_5_5(err, t51, ref55["muscle"], ch5["mean_performance_pattern"]["value"])
    write_table(e55, snakemake.output.fig_5_5)
    write_table(P.groups_fig_5_6(conf), snakemake.output.fig_5_6)
    write_table(P.configuration_improvement(conf), snakemake.output.improvement)
    # the reference muscle H (section 5.4.4); where it was not simulated, the mean-performance muscle, as
    # simulation_summary does for Figs 5.8-5.10
    ref = str(ch5["reference_muscle"]["value"])
    if ref not in set(err["animal"].astype(str)):
        ref = str(e55.set_index("quantity").loc["muscle", "value"])
        log.info("reference muscle not simulated: Fig 5.10 deltas of muscle %s", ref)
    write_table(P.deltas_fig_5_10(err, ref), snakemake.output.fig_5_10)
    log.info("chapter-5 printed numbers from %d error rows", len(err))
