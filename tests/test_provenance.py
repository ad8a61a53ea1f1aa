"""insectmodel.provenance: the library files a workflow script runs, found without importing anything, and a
digest that changes exactly when one of them changes (each rule passes it as a param, so Snakemake reruns the
jobs whose code changed)."""

from pathlib import Path

import pytest

from conftest import REPO
from insectmodel import provenance


def _package(tmp_path: Path) -> tuple[Path, Path]:
    """A small package named insectmodel: sub/b.py imports ..a relatively, a.py names a data file, c.py is unused."""
    root = tmp_path / "insectmodel"
    (root / "sub").mkdir(parents=True)
    (root / "data").mkdir()
    (root / "__init__.py").write_text("")
    (root / "a.py").write_text('from importlib import resources\nNAME = "thing.yaml"\n')
    (root / "c.py").write_text("X = 1\n")
    (root / "sub" / "__init__.py").write_text("")
    (root / "sub" / "b.py").write_text("def f():\n    from ..a import NAME\n    return NAME\n")
    (root / "sub" / "d.py").write_text("Y = 2\n")
    (root / "data" / "thing.yaml").write_text("k: 1\n")
    (root / "data" / "other.yaml").write_text("k: 2\n")
    script = tmp_path / "script.py"
    script.write_text("import os\nfrom insectmodel.sub import (\n    b,\n)\nb.f()\n")
    return root, script


def test_code_files_follow_absolute_relative_and_function_level_imports(tmp_path):
    root, script = _package(tmp_path)
    names = sorted(p.relative_to(root).as_posix() for p in provenance.code_files(script, root))
    # the whole subpackage sub (its modules may be loaded by name), a.py through the relative import inside a
    # function, the data file a.py names; not c.py, not the data file nobody names
    assert names == ["__init__.py", "a.py", "data/thing.yaml", "sub/__init__.py", "sub/b.py", "sub/d.py"]


def test_the_digest_changes_with_the_code_the_script_runs_and_only_with_it(tmp_path):
    root, script = _package(tmp_path)
    d0 = provenance.code_digest(script, root)
    (root / "c.py").write_text("X = 2\n")
    (root / "data" / "other.yaml").write_text("k: 3\n")
    provenance.clear_caches()
    assert provenance.code_digest(script, root) == d0
    for changed in (root / "a.py", root / "data" / "thing.yaml", root / "sub" / "d.py", script):
        changed.write_text(changed.read_text() + "\n# changed\n")
        provenance.clear_caches()
        d1 = provenance.code_digest(script, root)
        assert d1 != d0, f"a change of {changed.name} left the digest unchanged"
        d0 = d1


def test_the_workflow_scripts_code_sets():
    scripts = REPO / "workflow" / "scripts"
    root = provenance.package_root()
    units = lambda s: {p.relative_to(root).parts[0] for p in provenance.code_files(scripts / s)}
    assert {"rawdata.py", "timing.py"} <= units("kinetics_animal.py")
    assert not units("kinetics_animal.py") & {"stepping", "simulation", "fitting", "report"}
    step = units("stepping_run.py")
    assert {"stepping", "data"} <= step and "report" not in step
    data = {p.name for p in provenance.code_files(scripts / "stepping_run.py") if p.parent.name == "data"}
    assert data == {"stepping_model.yaml", "thesis_reference.yaml"}
    assert "stepping" not in units("fit_animal.py")


def test_a_missing_script_is_named():
    with pytest.raises(FileNotFoundError, match="no_such_script.py"):
        provenance.code_files(REPO / "workflow" / "scripts" / "no_such_script.py")
