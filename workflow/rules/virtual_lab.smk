# Virtual lab (issue 3): review plots of one animal's raw traces, and noise-free ("ideal")
# regenerations of the synthetic animals for the fits stage's recovery check.
# The committed raw_data/A..J are made with `insectmodel virtual-lab --regenerate` (not a rule:
# raw data are inputs of the workflow, not outputs).
import hashlib
from importlib.util import find_spec

from insectmodel.rawdata import PROTOCOLS as VL_PROTOCOLS

VL = config["virtual_lab"]
VL_REVIEW_ANIMAL = VL["review_animal"]
VL_FIGS = ("fig_3_1", "fig_3_2", "fig_3_8", "fig_3_10", "fig_3_13")
# Digest of the generator's code (the modules that the jobs import), not the files as inputs: input paths
# outside the run directory differ once a finished run is moved or run with --directory elsewhere, and
# made a copied run re-make every ideal animal; the digest is the same wherever the run lies.
# The virtual muscle also evaluates the chapter-3 curve formulas (muscle/) and their compiled versions (jit.py).
# Left out: the review plots and the passive-noise calibration study, which the generator never imports (a dpi
# change in the review plots re-made every noise-free animal and everything downstream).
_vl_pkg = Path(find_spec("insectmodel").submodule_search_locations[0])
_vl_code = hashlib.sha256()
_VL_NOT_GENERATOR = {"review.py", "passive_calibration.py"}
_vl_modules = [p for p in sorted(_vl_pkg.glob("virtual_lab/*.py")) if p.name not in _VL_NOT_GENERATOR]
for _module in _vl_modules + sorted(_vl_pkg.glob("muscle/*.py")) + [_vl_pkg / "jit.py"]:
    _vl_code.update(str(_module.relative_to(_vl_pkg)).encode())
    _vl_code.update(_module.read_bytes())
VL_CODE_SHA256 = _vl_code.hexdigest()


rule virtual_lab_review:
    input:
        metadata=RAW / VL_REVIEW_ANIMAL / "metadata.yaml",
        manifest=manifest_of(VL_REVIEW_ANIMAL),
    output:
        fig_3_1=report(RESULTS / "figures" / "fig_3_1.png", caption="../report/fig_3_1.rst", category="Chapter 3"),
        fig_3_2=report(RESULTS / "figures" / "fig_3_2.png", caption="../report/fig_3_2.rst", category="Chapter 3"),
        fig_3_8=report(RESULTS / "figures" / "fig_3_8.png", caption="../report/fig_3_8.rst", category="Chapter 3"),
        fig_3_10=report(RESULTS / "figures" / "fig_3_10.png", caption="../report/fig_3_10.rst", category="Chapter 3"),
        fig_3_13=report(RESULTS / "figures" / "fig_3_13.png", caption="../report/fig_3_13.rst", category="Chapter 3"),
        review=[
            report(
                RESULTS / "virtual_lab" / "review" / f"{p}.png",
                caption="../report/virtual_lab_review.rst",
                category="Virtual lab",
            )
            for p in VL_PROTOCOLS
        ],
        vector=[str(RESULTS / "figures" / f"{k}.svg") for k in VL_FIGS]
        + [str(RESULTS / "virtual_lab" / "review" / f"{p}.svg") for p in VL_PROTOCOLS],
    log:
        "logs/virtual_lab/review.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=500,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("virtual_lab_review.py"),  # its library code (common.smk)
        folder=lambda wc, input: str(Path(input.metadata).parent),
        figures=lambda wc, output: str(Path(output.fig_3_1).parent),
        review=lambda wc, output: str(Path(output.review[0]).parent),
    script:
        "../scripts/virtual_lab_review.py"


rule virtual_lab_ideal_animal:
    """Noise-free regeneration of a synthetic animal (same seed, sensor noise and drift off)."""
    input:
        settings=VL["settings"],
    output:
        directory(RESULTS / "virtual_lab" / "ideal" / "{animal}"),
    log:
        "logs/virtual_lab/ideal_{animal}.log",
    conda:
        ENV
    threads: 1
    resources:
        mem_mb=600,  # measured: benchmarks/measure_rule_resources.py, docs/development.md
        runtime=2,
    params:
        code=code_version("virtual_lab_ideal.py"),  # its library code (common.smk)
        seed=lambda wc: VL["seeds"][wc.animal],
        # the generator's code: a changed virtual muscle re-makes the ideal recordings (params trigger)
        code_sha256=VL_CODE_SHA256,
    script:
        "../scripts/virtual_lab_ideal.py"


ALL_TARGETS.append(str(RESULTS / "figures" / "fig_3_1.png"))
ALL_TARGETS.append(str(RESULTS / "virtual_lab" / "review" / "passive_stretch.png"))
