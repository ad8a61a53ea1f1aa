"""Rule hill_stepping_video: a video of the leg driven by one animal's fitted extensor (MUJOCO_GL=egl)."""
import os

os.environ.setdefault("MUJOCO_GL", "egl")

from insectmodel.logs import script_logging  # noqa: E402
from insectmodel.stepping import hill_pipeline  # noqa: E402

with script_logging(snakemake.log[0]) as log:
    animal = snakemake.params.animal
    own, _source = hill_pipeline.own_model_from_inputs(animal, dict(snakemake.input.items()), log=log)
    n = hill_pipeline.video(snakemake.config, animal, own, snakemake.params.folder, snakemake.output.video, log=log)
    log.info("wrote %s frames", n)
