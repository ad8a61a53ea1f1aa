"""Conventions of the workflow and the package (issue 12): strict config schema, snakefmt, version, licence and
citation, the lock file, reproducible vector figures beside every PNG."""

from __future__ import annotations

import copy
import importlib.metadata
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402
import yaml  # noqa: E402
from packaging.markers import default_environment  # noqa: E402
from packaging.requirements import Requirement  # noqa: E402
from packaging.utils import canonicalize_name  # noqa: E402
from packaging.version import Version  # noqa: E402
from snakemake.utils import validate  # noqa: E402

from conftest import REPO  # noqa: E402
from insectmodel import cli  # noqa: E402
from insectmodel.plotting import save_figure, svg_path  # noqa: E402

SCHEMA = str(REPO / "workflow" / "schemas" / "config.schema.yaml")
PYPROJECT = tomllib.loads((REPO / "pyproject.toml").read_text())
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def _config(path="config/config.yaml"):
    return yaml.safe_load((REPO / path).read_text())


# ---- config schema ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("path", ["config/config.yaml", ".test/config/config.yaml"])
def test_shipped_configs_are_valid(path):
    validate(_config(path), SCHEMA)


OPEN_MAPS = {("virtual_lab", "seeds"), ("report", "tolerances"), ("stepping", "model")}


def _sections(node, where=()):
    """Every mapping of the shipped config that the schema describes key by key (all but the open maps)."""
    if isinstance(node, dict):
        if where not in OPEN_MAPS:
            yield where
        for k, v in node.items():
            yield from _sections(v, (*where, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            if isinstance(v, dict):
                yield from _sections(v, (*where, i))


def test_a_misspelt_key_anywhere_is_an_error_naming_it():
    base = _config()
    places = list(_sections(base))
    assert len(places) > 15  # top level and every nested section of the shipped config
    for where in places:
        cfg = copy.deepcopy(base)
        node = cfg
        for k in where:
            node = node[k]
        node["bootstrap_replicatez"] = 1
        with pytest.raises(Exception, match=r"'bootstrap_replicatez' was unexpected") as err:
            validate(cfg, SCHEMA)
        assert type(err.value).__name__ == "WorkflowError", where


def _parse_with(tmp_path, override: dict):
    cfg = tmp_path / "override.yaml"
    cfg.write_text(yaml.safe_dump(override))
    # parsing the Snakefile validates the config (and runs the parse-time key checks); no DAG is needed
    return subprocess.run([*SNAKEMAKE, "--list-rules", "--configfile", str(cfg)], cwd=REPO, capture_output=True,
                          text=True)


@pytest.mark.parametrize("override, message", [
    ({"fits": {"bootstrap_replicate": 5}}, "'bootstrap_replicate' was unexpected"),
    ({"simulaton": {"dt_s": 0.001}}, "'simulaton' was unexpected"),
    ({"stepping": {"model": {"gravity_mm_s": 9810.0}}}, "unknown key 'gravity_mm_s'"),
    ({"report": {"tolerances": {"table_4_l": {"rel": 0.1, "abs": 0.0, "why": "typo"}}}}, "unknown item(s) ['table_4_l']"),
])
def test_the_workflow_refuses_a_misspelt_key_and_names_it(tmp_path, override, message):
    proc = _parse_with(tmp_path, override)
    assert proc.returncode != 0, proc.stdout
    assert message in proc.stdout + proc.stderr


def test_the_workflow_accepts_correctly_spelt_overrides(tmp_path):
    proc = _parse_with(tmp_path, {"fits": {"bootstrap_replicates": 5}, "stepping": {"model": {"gravity_mm_s2": 9810.0}},
                                  "report": {"tolerances": {"table_4_1": {"rel": 0.1, "abs": 0.0, "why": "ok"}}}})
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "validate_animal" in proc.stdout


# ---- formatting ----------------------------------------------------------------------------------------------
def test_snakefmt_check_passes():
    exe = Path(sys.executable).with_name("snakefmt")
    cmd = [str(exe)] if exe.is_file() else [sys.executable, "-m", "snakefmt"]
    proc = subprocess.run([*cmd, "--check", "Snakefile", "workflow/"], cwd=REPO, capture_output=True, text=True)
    assert proc.returncode == 0, f"snakefmt would change files (run `snakefmt Snakefile workflow/`):\n{proc.stderr}"


# ---- version, licence, citation ------------------------------------------------------------------------------
def test_version_option_prints_the_package_version(capsys):
    with pytest.raises(SystemExit) as done:
        cli.main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out.strip() == f"insectmodel {PYPROJECT['project']['version']}"


def test_licence_and_citation_agree_with_pyproject():
    assert PYPROJECT["project"]["license"]["text"] == "MIT"
    assert (REPO / "LICENSE").read_text().startswith("MIT License\n")
    cff = yaml.safe_load((REPO / "CITATION.cff").read_text(encoding="utf-8"))
    assert cff["cff-version"] == "1.2.0" and cff["type"] == "software"
    assert cff["version"] == PYPROJECT["project"]["version"]
    assert cff["license"] == "MIT"
    assert cff["title"].startswith(PYPROJECT["project"]["name"])
    thesis = [r for r in cff["references"] if r["type"] == "thesis"]
    assert len(thesis) == 1 and thesis[0]["year"] == 2010 and thesis[0]["authors"][0]["family-names"] == "Blümel"


# ---- lock file -----------------------------------------------------------------------------------------------
def _lock_pins() -> dict[str, Version]:
    pins = {}
    for n, line in enumerate((REPO / "requirements.lock").read_text().splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        m = re.fullmatch(r"([A-Za-z0-9._-]+)==([^\s;]+)", line)
        assert m, f"requirements.lock line {n}: {line!r} is not an exact pin name==version"
        pins[canonicalize_name(m.group(1))] = Version(m.group(2))
    return pins


def _applies(req: Requirement, extras=("",)) -> bool:
    if req.marker is None:
        return True
    return any(req.marker.evaluate({**default_environment(), "extra": e}) for e in extras)


def test_lock_pins_every_dependency_of_pyproject_within_its_bounds():
    pins = _lock_pins()
    direct = [*PYPROJECT["project"]["dependencies"], *PYPROJECT["project"]["optional-dependencies"]["test"]]
    for spec in direct:
        req = Requirement(spec)
        if not _applies(req):
            continue
        name = canonicalize_name(req.name)
        assert name in pins, f"requirements.lock has no pin of {req.name} (pyproject: {spec}); run .ci/update-lock.sh"
        assert req.specifier.contains(pins[name], prereleases=True), (
            f"requirements.lock pins {req.name}=={pins[name]}, outside pyproject's {spec}; run .ci/update-lock.sh")


def test_lock_covers_every_package_the_dependencies_pull_in():
    """Walk the installed requirement tree of insectmodel[test] (extras included): every package in it is pinned."""
    pins = _lock_pins()
    todo = [(Requirement(s), ("", "test")) for s in importlib.metadata.requires("insectmodel") or []]
    seen, missing = set(), []
    while todo:
        req, extras = todo.pop()
        if not _applies(req, extras):
            continue
        name = canonicalize_name(req.name)
        key = (name, tuple(sorted(req.extras)))
        if name == "insectmodel" or key in seen:
            continue
        seen.add(key)
        if name not in pins:
            missing.append(f"{req.name} (required as {req})")
            continue
        try:
            sub = importlib.metadata.requires(req.name) or []
        except importlib.metadata.PackageNotFoundError:
            continue  # not installed here: its own requirements cannot be walked, its pin was checked
        todo += [(Requirement(s), ("", *sorted(req.extras))) for s in sub]
    assert not missing, f"packages the dependencies need but requirements.lock does not pin: {missing}"


# ---- figures: PNG + reproducible SVG -------------------------------------------------------------------------
def _draw(path):
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0, 1, 2], [0, 1, 0.5], label="a line")
    ax.fill_between([0, 1, 2], [0, 0.5, 0.2], alpha=0.3)
    ax.set_title("title")
    ax.legend()
    return save_figure(fig, path, dpi=40)


def test_save_figure_writes_a_png_and_a_byte_reproducible_svg(tmp_path):
    a, b = _draw(tmp_path / "a" / "f.png"), _draw(tmp_path / "b" / "f.png")
    assert a.read_bytes() == b.read_bytes()
    sa, sb = svg_path(a), svg_path(b)
    assert sa.name == "f.svg" and sa.read_bytes() == sb.read_bytes()
    text = sa.read_text()
    assert text.lstrip().startswith("<?xml") and "<svg" in text and "<dc:date>" not in text
    assert a.read_bytes().startswith(b"\x89PNG")
    with pytest.raises(ValueError, match="must end in .png"):
        _draw(tmp_path / "c" / "f.svg")


def test_every_figure_of_the_library_goes_through_save_figure():
    offenders = []
    for p in sorted((REPO / "src" / "insectmodel").rglob("*.py")):
        if p.name == "plotting.py":
            continue
        for n, line in enumerate(p.read_text().splitlines(), 1):
            if ".savefig(" in line:
                offenders.append(f"{p.relative_to(REPO)}:{n}")
    assert not offenders, f"figures saved without their SVG twin (use insectmodel.plotting.save_figure): {offenders}"
