"""Which library code a workflow script runs, and a digest of it, so that a code change reruns its jobs.

Snakemake reruns a job when its inputs, its params or its own script change, not when the library code the
script calls changes: after an edit of, say, ``stepping/body.py`` a plain ``snakemake`` would keep the old
stepping results.  Each rule therefore carries ``params: code=code_version("<script>.py")`` (common.smk), the
digest of :func:`code_files`; Snakemake's default rerun trigger ``params`` then reruns exactly the jobs whose
code changed, and with them everything downstream.

:func:`code_files` is static (nothing is imported): the script's ``insectmodel`` imports (absolute or relative,
also inside functions), followed transitively.  The unit is a subpackage: a module
of ``insectmodel.fitting`` brings in every module of ``insectmodel.fitting`` (packages load some of their modules
by name at run time, e.g. ``fitting/__init__.py``), a top-level module (``rawdata.py``) only itself.  A file of
``insectmodel/data/`` counts when its name appears in the text of a file counted.  Deliberately conservative: a
change in a unit a script does not need may rerun it; a change in one it needs always does.
"""

from __future__ import annotations

import functools
import hashlib
import re
from pathlib import Path

PACKAGE = "insectmodel"


def package_root() -> Path:
    """The folder of the importable ``insectmodel`` package (the code that jobs run)."""
    import insectmodel

    return Path(insectmodel.__file__).resolve().parent


_FROM = re.compile(r"^[ \t]*from[ \t]+(\.*[\w.]*)[ \t]+import[ \t]+(\([^)]*\)|[^\n]*)", re.M)
_IMPORT = re.compile(r"^[ \t]*import[ \t]+([^\n]+)", re.M)


def _names(text: str) -> list[str]:
    text = text.split("#")[0].strip("()\\ \t\n")
    return [n.split(" as ")[0].strip("()\\ \t\n") for n in re.split(r"[,\n]", text) if n.split("#")[0].strip("()\\ \t")]


@functools.lru_cache(maxsize=None)
def _imported_names(path: Path, module: str | None) -> frozenset[str]:
    """Fully qualified names that `path` imports from the package (``module``: its own dotted name).

    A text scan of ``import`` / ``from ... import`` statements at the start of a line (at any indentation, so
    imports inside functions count; parenthesised lists may span lines); an import-like line in a docstring
    counts too, which can only add a dependency."""
    text = _text(path)
    out = set()
    for m in _IMPORT.finditer(text):
        out.update(n for n in _names(m.group(1)) if n.split(".")[0] == PACKAGE)
    for m in _FROM.finditer(text):
        target, names = m.group(1), _names(m.group(2))
        level = len(target) - len(target.lstrip("."))
        if level:
            if module is None:
                continue
            base = module.split(".")
            base = base if path.name == "__init__.py" else base[:-1]
            base = base[: len(base) - (level - 1)] if level > 1 else base
            rest = target[level:]
            prefix = ".".join(base + ([rest] if rest else []))
        else:
            prefix = target
        if prefix.split(".")[0] != PACKAGE:
            continue
        out.add(prefix)
        out.update(f"{prefix}.{n}" for n in names if n and n != "*")
    return frozenset(out)


@functools.lru_cache(maxsize=None)
def _unit(name: str, root: Path) -> tuple[Path, ...]:
    """The files of the unit that provides `name` (a subpackage's every module, or one top-level module)."""
    parts = name.split(".")[1:]
    if not parts:
        return (root / "__init__.py",)
    first = root / parts[0]
    if first.is_dir():
        return tuple(sorted(p for p in first.rglob("*.py") if "__pycache__" not in p.parts))
    if (root / f"{parts[0]}.py").is_file():
        return (root / f"{parts[0]}.py",)
    return ()  # an attribute of the package's __init__ (e.g. a re-exported name)


def _module_name(path: Path, root: Path) -> str:
    rel = path.relative_to(root).with_suffix("")
    parts = [PACKAGE, *rel.parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


@functools.lru_cache(maxsize=None)
def _closure(script: Path, root: Path) -> tuple[Path, ...]:
    files = {root / "__init__.py"}
    todo = [(script, None)]
    seen_scripts = set()
    seen_units = set()  # a unit's files depend only on the first name after the package (see _unit)
    while todo:
        path, module = todo.pop()
        if path in seen_scripts:
            continue
        seen_scripts.add(path)
        for name in _imported_names(path, module):
            unit = name.split(".", 2)[1] if "." in name else ""
            if unit in seen_units:
                continue
            seen_units.add(unit)
            for f in _unit(name, root):
                if f not in files:
                    files.add(f)
                    todo.append((f, _module_name(f, root)))
    data = root / "data"
    if data.is_dir():
        for d in sorted(data.iterdir()):
            if d.is_file() and d.suffix != ".py" and any(d.name in _text(f) for f in files | {script}):
                files.add(d)
    return tuple(sorted(files))


@functools.lru_cache(maxsize=None)
def _text(path: Path) -> str:
    return path.read_text(errors="replace")


def code_files(script: str | Path, root: str | Path | None = None) -> list[Path]:
    """The library files (modules and data) that `script` runs, sorted."""
    script = Path(script).resolve()
    if not script.is_file():
        raise FileNotFoundError(f"code_files: workflow script {script} does not exist")
    return list(_closure(script, Path(root).resolve() if root else package_root()))


def code_digest(script: str | Path, root: str | Path | None = None) -> str:
    """16 hex digits of the SHA-256 of the script and of its :func:`code_files` (paths relative to the package)."""
    script = Path(script).resolve()
    root = Path(root).resolve() if root else package_root()
    h = hashlib.sha256()
    h.update(b"script\0" + _file_digest(script) + b"\0")
    for f in code_files(script, root):
        h.update(f.relative_to(root).as_posix().encode() + b"\0" + _file_digest(f) + b"\0")
    return h.hexdigest()[:16]


@functools.lru_cache(maxsize=None)
def _file_digest(path: Path) -> bytes:
    return hashlib.sha256(path.read_bytes()).digest()


def clear_caches():
    """Forget every file read so far (the caches last the process: one Snakemake parse, or a test)."""
    for f in (_closure, _imported_names, _unit, _text, _file_digest):
        f.cache_clear()
