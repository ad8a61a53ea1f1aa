"""Rule hill_stepping_video: a video of the leg driven by one animal's fitted extensor (MUJOCO_GL=egl)."""
import os

os.environ.setdefault("MUJOCO_GL", "egl")

from insectmodel.logs import script_logging  # noqa: E402
from insectmodel.stepping import hill_pipeline  # noqa: E402

with script_logging(snakemake.log[0]) as log:
    params = dict(zip(snakemake.params.param_animals, snakemake.input.params))
    paradigms = dict(zip(snakemake.params.sim_animals, snakemake.input.paradigms))
    n = hill_pipeline.video(snakemake.config, snakemake.params.animal, params, paradigms, snakemake.params.folder,
                            snakemake.output.video, log=log)
    log.info("wrote %s frames", n)
