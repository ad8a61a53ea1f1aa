"""Rule chapter_4_figures: Figs 4.1-4.11 across the animals that passed validation.

Fig 4.11 marks the significant Spearman pairs: computed here with the same function as the Spearman
table of rule population_tables, so that the two rules run side by side."""
from pathlib import Path

from insectmodel.fitting import read_points
from insectmodel.logs import script_logging
from insectmodel.population import tables as T
from insectmodel.population.figures import chapter_4_figures

with script_logging(snakemake.log[0]) as log:
    params = T.read_parameter_tables({Path(p).parent.name: p for p in snakemake.input.parameters})
    points = {Path(p).parent.name: read_points(p) for p in snakemake.input.points}
    m = T.parameter_matrix(params)
    sp = T.spearman_pairs(m)
    out = chapter_4_figures(m, points, sp, snakemake.params.example, Path(snakemake.output[0]).parent)
    log.info("wrote %s", ", ".join(str(p) for p in out))
