"""Render the HTML reports with the Jinja2 templates of ``report/templates/``.

* :func:`build_index` - ``reports/index.html``: every registry item chapter by chapter (figures embedded,
  tables as HTML beside the published values), the list of items not regenerated with the reason, the
  data provenance (animals, synthetic or recorded, generator version and seed) and software versions.
* :func:`build_animal_page` - ``reports/animals/<id>.html``: validation result and rejected trials, raw
  traces, and every table and figure of the per-animal stage folders (:data:`registry.ANIMAL_SECTIONS`).

Figures are copied next to the pages (``reports/assets/``, ``reports/animals/<id>_files/``), so the pages
work opened from disk and can be moved as one folder.  No JavaScript; no HTML is written in Python.
"""

from __future__ import annotations

import importlib.metadata
import json
import math
import platform
import shutil
from pathlib import Path
from typing import Any, Iterable

import jinja2
import pandas as pd

from insectmodel import __version__, rawdata, reference
from insectmodel.report import compare, registry
from insectmodel.report.registry import Item

IMAGE_SUFFIXES = (".png", ".svg")
MAX_TABLE_ROWS = 200
MAX_TABLE_BYTES = 300_000  # larger per-animal tables (e.g. full simulation traces) are named, not shown
SOFTWARE = ("numpy", "pandas", "scipy", "cvxpy", "matplotlib", "mujoco", "snakemake", "jinja2", "pyyaml")


def environment() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.PackageLoader("insectmodel.report", "templates"),
        autoescape=jinja2.select_autoescape(["html"]),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )


# ------------------------------------------------------------------------------------------ helpers
def fmt(v: Any) -> str:
    """Cell text: floats with 4 significant digits; strings (as written in a TSV) unchanged."""
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.4g}"
    return str(v)


def fmt_num(v: Any) -> str:
    """A reference or regenerated value for a comparison cell (numbers to 4 significant digits)."""
    num = compare.as_number(v)
    if num is not None and not isinstance(v, str):
        return f"{num:.4g}"
    if num is not None and isinstance(v, str):
        try:
            return f"{float(v):.4g}"
        except ValueError:
            return v
    return fmt(v)


def table_view(df: pd.DataFrame, max_rows: int = MAX_TABLE_ROWS, highlight: dict[str, str] | None = None) -> dict:
    """A DataFrame as {columns, rows: [[{text, cls}]], truncated}. ``highlight``: column -> css class
    applied to rows whose value in that column is truthy-looking (e.g. rejected trials)."""
    cols = [str(c) for c in df.columns]
    rows = []
    for _, r in df.head(max_rows).iterrows():
        cells = [{"text": fmt(r[c]), "cls": ""} for c in df.columns]
        cls = ""
        for col, css in (highlight or {}).items():
            if col in df.columns and str(r[col]).strip().lower() in ("error", "false", "no", "rejected", "failed",
                                                                     "excluded", "0"):
                cls = css
        rows.append({"cells": cells, "cls": cls})
    return {"columns": cols, "rows": rows, "truncated": max(0, len(df) - max_rows)}


def reference_view(ref: pd.DataFrame) -> dict:
    df = ref.copy()
    df.insert(0, "", df.index)
    return table_view(df)


def comparison_view(cmp: compare.Comparison) -> dict:
    rows = []
    for label, cells in zip(cmp.rows, cmp.cells):
        out = []
        for c in cells:
            if c.status == "empty":
                out.append({"text": "", "sub": "", "cls": "empty", "title": "no published value"})
                continue
            if c.status == "absent":
                out.append({"text": "–", "sub": f"thesis {fmt_num(c.reference)}", "cls": "beyond",
                            "title": "no regenerated value"})
                continue
            if c.status in ("text-ok", "text-differs"):
                out.append({"text": fmt(c.regenerated), "sub": f"thesis {fmt(c.reference)}",
                            "cls": "beyond" if c.beyond else "within",
                            "title": "text equal" if not c.beyond else "text differs"})
                continue
            rel = f" ({c.rel * 100:+.1f} %)" if c.rel is not None else ""
            out.append({"text": fmt_num(c.regenerated), "sub": f"thesis {fmt_num(c.reference)}, Δ {c.diff:+.3g}{rel}",
                        "cls": "beyond" if c.beyond else "within",
                        "title": "beyond tolerance" if c.beyond else "within tolerance"})
        rows.append({"label": label, "cells": out})
    return {
        "columns": cmp.columns, "rows": rows, "n_compared": cmp.n_compared, "n_beyond": cmp.n_beyond,
        "tolerance": cmp.tolerance.text(), "note": cmp.note, "pairs": cmp.pairs, "ok": cmp.ok,
        "unmatched_rows": cmp.unmatched_rows, "extra_rows": cmp.extra_rows,
        "unmatched_columns": cmp.unmatched_columns,
    }


def _copy(src: Path, dest_dir: Path, name: str | None = None) -> str:
    dest_dir.mkdir(parents=True, exist_ok=True)
    dest = dest_dir / (name or src.name)
    shutil.copyfile(src, dest)
    return dest.name


def software_versions() -> list[tuple[str, str]]:
    out = [("python", platform.python_version()), ("insectmodel", __version__)]
    for name in SOFTWARE:
        try:
            out.append((name, importlib.metadata.version(name)))
        except importlib.metadata.PackageNotFoundError:
            out.append((name, "not installed"))
    return out


def _read_status(results_dir: Path, animal: str) -> dict | None:
    path = results_dir / "validation" / f"{animal}.status.json"
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from exc


def animal_provenance(raw_dir: Path, results_dir: Path, animals: Iterable[str]) -> list[dict]:
    """One row per animal: source kind, generator, version, seed, validation verdict."""
    rows = []
    for a in animals:
        row: dict[str, Any] = {"id": a, "page": f"animals/{a}.html", "kind": "", "generator": "", "version": "",
                               "seed": "", "date": "", "problem": ""}
        try:
            meta = rawdata.read_metadata(raw_dir / a / "metadata.yaml")
            src = meta.get("source") or {}
            row.update(kind=src.get("kind", ""), generator=src.get("generator", ""),
                       version=str(src.get("version", "")), seed=str(src.get("seed", "")), date=str(meta.get("date")))
        except rawdata.RawDataError as exc:
            row["problem"] = str(exc)
        status = _read_status(results_dir, a)
        row["valid"] = None if status is None else bool(status.get("valid"))
        row["rejected"] = ", ".join(status.get("rejected_trials", [])) if status else ""
        rows.append(row)
    return rows


# ------------------------------------------------------------------------------------------- items
def _images_of(item: Item, results_dir: Path) -> list[Path]:
    found = [results_dir / o for o in item.image_outputs if (results_dir / o).is_file()]
    if item.image_outputs:
        folder = (results_dir / item.image_outputs[0]).parent
        if folder.is_dir():
            variants = sorted(p for p in folder.glob(f"{item.key}_*") if p.suffix in IMAGE_SUFFIXES)
            found += [p for p in variants if p not in found]
    return _without_svg_twins(found)


def _without_svg_twins(paths: list[Path]) -> list[Path]:
    """An SVG twin of a PNG (insectmodel.plotting.save_figure) is not shown twice: the PNG links it."""
    pngs = {p.with_suffix("") for p in paths if p.suffix == ".png"}
    return [p for p in paths if not (p.suffix == ".svg" and p.with_suffix("") in pngs)]


def _svg_link(png: Path, dest_dir: Path, assets_rel: str, name: str | None = None) -> str:
    """Copy the SVG twin of a shown PNG beside its copy and return its link ("" if there is none)."""
    svg = png.with_suffix(".svg")
    if png.suffix != ".png" or not svg.is_file():
        return ""
    return f"{assets_rel}/{_copy(svg, dest_dir, None if name is None else Path(name).with_suffix('.svg').name)}"


def _reference_frame(item: Item) -> tuple[pd.DataFrame | None, str]:
    if not item.reference:
        return None, ""
    try:
        ref_item = reference.item(item.reference)
    except KeyError:
        return None, f"published values not yet transcribed (no item {item.reference!r} in thesis_reference.yaml)"
    source = ref_item.get("source", "") if isinstance(ref_item, dict) else ""
    if item.compare == "pairs":
        pairs = ", ".join("–".join(p) for p in ref_item.get("significant_pairs", []))
        df = pd.DataFrame({"significant pairs": [pairs], "alpha": [ref_item.get("alpha")]}, index=["thesis"])
        return df, source
    return compare.frame_from_reference(ref_item), source


def item_view(item: Item, results_dir: Path, assets_dir: Path, assets_rel: str, produced: set[str] | None,
              report_config: dict | None) -> dict:
    images = _images_of(item, results_dir)
    # the first table is the one compared with the reference; further tables are shown as they are
    tables = [results_dir / o for o in item.data_outputs if (results_dir / o).is_file()]
    present = bool(images or tables)
    has_producer = None if produced is None else item.key in produced
    ref_df, ref_source = _reference_frame(item)
    view: dict[str, Any] = {
        "key": item.key, "label": item.label, "short": item.short, "title": item.title, "section": item.section,
        "anchor": item.anchor, "kind": item.kind, "schematic": item.schematic,
        "outputs": [f"results/{o}" for o in item.outputs],
        "status": "present" if present else "missing",
        "reason": "" if present else registry.missing_reason(item, has_producer),
        "images": [f"{assets_rel}/{_copy(p, assets_dir)}" for p in images],
        "videos": [f"{assets_rel}/{_copy(results_dir / o, assets_dir)}" for o in item.outputs
                   if o.endswith(".mp4") and (results_dir / o).is_file()],
        "image_names": [p.name for p in images],
        "image_svgs": [_svg_link(p, assets_dir, assets_rel) for p in images],
        "tables": [], "reference": None, "reference_source": ref_source, "reference_note": "",
        "evidence": item.evidence, "evidence_text": registry.EVIDENCE[item.evidence],
    }
    if ref_df is not None:
        view["reference"] = reference_view(ref_df)
    elif ref_source:
        view["reference_note"] = ref_source
    for path in tables:
        entry: dict[str, Any] = {"name": path.name, "table": None, "comparison": None, "error": ""}
        try:
            df = compare.read_table(path)
            entry["table"] = table_view(df)
            if item.compare and ref_df is not None and path == results_dir / item.data_outputs[0]:
                tol = compare.tolerance_for(item.key, report_config)
                cmp = compare.compare_item(item.key, item.compare, path, item.reference, tol, item.keyed)
                entry["comparison"] = comparison_view(cmp)
        except ValueError as exc:
            entry["error"] = str(exc)
        view["tables"].append(entry)
    return view


def _other_outputs(results_dir: Path, assets_dir: Path, assets_rel: str) -> dict:
    """Pooled figures and tables under results/{figures,tables} that no registry item claims."""
    claimed = set()
    for it in registry.REGISTRY:
        claimed.update(it.outputs)
    keys = [it.key for it in registry.REGISTRY]
    figures, tables = [], []
    fig_dir, tab_dir = results_dir / "figures", results_dir / "tables"
    if fig_dir.is_dir():
        for p in _without_svg_twins(sorted(fig_dir.iterdir())):
            rel = f"figures/{p.name}"
            if p.suffix not in IMAGE_SUFFIXES or rel in claimed or any(p.stem.startswith(k + "_") or p.stem == k
                                                                         for k in keys):
                continue
            figures.append({"name": p.name, "src": f"{assets_rel}/{_copy(p, assets_dir)}",
                            "svg": _svg_link(p, assets_dir, assets_rel)})
    if tab_dir.is_dir():
        for p in sorted(tab_dir.glob("*.tsv")):
            if f"tables/{p.name}" in claimed:
                continue
            try:
                tables.append({"name": p.name, "table": table_view(compare.read_table(p)), "error": ""})
            except ValueError as exc:
                tables.append({"name": p.name, "table": None, "error": str(exc)})
    return {"figures": figures, "tables": tables}


def _population_study(results_dir: Path, assets_dir: Path, assets_rel: str) -> dict | None:
    """The opt-in population study's figure and tables (issue 17), or None where it has not run."""
    fig = results_dir / registry.POPULATION_STUDY_FIGURE
    if not fig.is_file():
        return None
    tables = []
    for name, title in registry.POPULATION_STUDY_TABLES:
        p = fig.parent / name
        if p.is_file():
            tables.append({"name": name, "title": title, "table": table_view(compare.read_table(p))})
    return {"figure": f"{assets_rel}/{_copy(fig, assets_dir, 'population_study_power.png')}",
            "svg": _svg_link(fig, assets_dir, assets_rel, "population_study_power.svg"), "tables": tables}


def _reset_dir(path: Path) -> None:
    if path.exists():
        shutil.rmtree(path)
    path.mkdir(parents=True)


# ------------------------------------------------------------------------------------------- pages
def build_index(results_dir: Path | str, raw_dir: Path | str, out_html: Path | str, *, animals: Iterable[str],
                produced: set[str] | None = None, report_config: dict | None = None,
                assets_dir: Path | str | None = None) -> Path:
    """Write the index page; ``produced``: registry keys some workflow rule produces (None: unknown)."""
    results_dir, raw_dir, out_html = Path(results_dir), Path(raw_dir), Path(out_html)
    assets_dir = Path(assets_dir) if assets_dir else out_html.parent / "assets"
    _reset_dir(assets_dir)
    assets_rel = assets_dir.relative_to(out_html.parent).as_posix()
    animals = list(animals)
    chapters = []
    all_views = []
    for ch, title in registry.CHAPTERS.items():
        views = [item_view(it, results_dir, assets_dir, assets_rel, produced, report_config)
                 for it in registry.items_of_chapter(ch)]
        all_views += views
        chapters.append({"number": ch, "title": title, "anchor": f"chapter-{ch}", "entries": views,
                         "n_present": sum(v["status"] == "present" for v in views)})
    comparisons = [t["comparison"] for v in all_views for t in v["tables"] if t["comparison"]]
    by_evidence = {}
    for v in all_views:
        for t in v["tables"]:
            c = t["comparison"]
            if c:
                e = by_evidence.setdefault(v["evidence"], {"evidence": v["evidence"], "items": 0, "cells": 0,
                                                          "within": 0, "text": registry.EVIDENCE[v["evidence"]]})
                e["items"] += 1
                e["cells"] += c["n_compared"]
                e["within"] += c["n_compared"] - c["n_beyond"]
    summary = {
        "n_items": len(all_views),
        "n_present": sum(v["status"] == "present" for v in all_views),
        "n_compared": len(comparisons),
        "n_cells": sum(c["n_compared"] for c in comparisons),
        "n_beyond": sum(c["n_beyond"] for c in comparisons),
        "by_evidence": [by_evidence[k] for k in registry.EVIDENCE if k in by_evidence],
        "n_independent_within": by_evidence.get("independent", {}).get("within", 0),
        "n_independent": by_evidence.get("independent", {}).get("cells", 0),
    }
    validation_summary = results_dir / "validation" / "summary.tsv"
    context = {
        "title": "insectmodel: reproduction of Blümel (2010)",
        "chapters": chapters,
        "missing": [v for v in all_views if v["status"] == "missing"],
        "summary": summary,
        "animals": animal_provenance(raw_dir, results_dir, animals),
        "software": software_versions(),
        "validation_summary": (table_view(compare.read_table(validation_summary))
                               if validation_summary.is_file() else None),
        "other": _other_outputs(results_dir, assets_dir, assets_rel),
        "tolerances": _tolerance_rows(report_config),
        "population_study": _population_study(results_dir, assets_dir, assets_rel),
    }
    html = environment().get_template("index.html").render(**context)
    out_html.parent.mkdir(parents=True, exist_ok=True)
    out_html.write_text(html, encoding="utf-8")
    return out_html


def _tolerance_rows(report_config: dict | None) -> list[dict]:
    rows = []
    for it in registry.REGISTRY:
        if it.compare:
            tol = compare.tolerance_for(it.key, report_config)
            rows.append({"label": it.label, "anchor": it.anchor, "text": tol.text()})
    return rows


ROW_FLAGS = {"severity": "rejected", "status": "rejected", "ok": "rejected", "used": "rejected"}


def _json_pairs(path: Path) -> list[tuple[str, str]]:
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        return [("problem", f"{path.name}: not valid JSON ({exc})")]
    if not isinstance(data, dict):
        return [("value", json.dumps(data, sort_keys=True))]
    return [(str(k), v if isinstance(v, str) else json.dumps(v, sort_keys=True)) for k, v in sorted(data.items())]


def _validation_view(results_dir: Path, animal: str) -> dict:
    status = _read_status(results_dir, animal)
    table_path = results_dir / "validation" / f"{animal}.tsv"
    view: dict[str, Any] = {"status": None, "table": None, "rejected": [], "findings": None}
    if status is not None:
        view["status"] = {k: (", ".join(map(str, v)) if isinstance(v, list) else
                              ", ".join(f"{a}: {'yes' if b else 'no'}" for a, b in v.items())
                              if isinstance(v, dict) else v)
                          for k, v in sorted(status.items())}
        view["rejected"] = list(status.get("rejected_trials", []))
        view["valid"] = bool(status.get("valid"))
    if table_path.is_file():
        df = compare.read_table(table_path)
        view["table"] = table_view(df, highlight={"severity": "rejected"})
    return view


def build_animal_page(animal: str, raw_dir: Path | str, results_dir: Path | str, out_html: Path | str, *,
                      traces_dir: Path | str | None = None, assets_dir: Path | str | None = None) -> Path:
    """Write one animal's page. ``traces_dir``: folder of its raw-trace plots (:mod:`report.traces`)."""
    raw_dir, results_dir, out_html = Path(raw_dir), Path(results_dir), Path(out_html)
    assets_dir = Path(assets_dir) if assets_dir else out_html.parent / f"{animal}_files"
    _reset_dir(assets_dir)
    assets_rel = assets_dir.relative_to(out_html.parent).as_posix()
    prov = animal_provenance(raw_dir, results_dir, [animal])[0]
    meta: list[tuple[str, str]] = []
    try:
        m = rawdata.read_metadata(raw_dir / animal / "metadata.yaml")
        meta = [(k, json.dumps(v, sort_keys=True) if isinstance(v, dict) else str(v)) for k, v in m.items()]
    except rawdata.RawDataError as exc:
        meta = [("problem", str(exc))]
    traces: dict[str, Any] = {"images": [], "unreadable": None}
    if traces_dir is not None and Path(traces_dir).is_dir():
        td = Path(traces_dir)
        sub = assets_dir / "raw"
        order = {name: i for i, name in enumerate(rawdata.PROTOCOLS)}  # session order of the protocols
        for p in _without_svg_twins(sorted(td.iterdir(), key=lambda q: (order.get(q.stem, len(order)), q.name))):
            if p.suffix in IMAGE_SUFFIXES:
                traces["images"].append({"name": p.stem.replace("_", " "),
                                         "src": f"{assets_rel}/raw/{_copy(p, sub)}",
                                         "svg": _svg_link(p, sub, f"{assets_rel}/raw")})
        bad = td / "unreadable.tsv"
        if bad.is_file():
            df = compare.read_table(bad)
            traces["unreadable"] = table_view(df) if len(df) else None
    sections = []
    for sec in registry.ANIMAL_SECTIONS:
        entry: dict[str, Any] = {"key": sec.key, "title": sec.title, "anchor": f"section-{sec.key}",
                                 "figures": [], "tables": [], "records": [],
                                 "folders": sec.folders_for(animal)}
        for folder in sec.folders_for(animal):
            base = results_dir / folder
            if not base.is_dir():
                continue
            for p in _without_svg_twins(sorted(base.rglob("*"))):
                if not p.is_file():
                    continue
                rel = p.relative_to(base).as_posix()
                if p.suffix in IMAGE_SUFFIXES:
                    name = f"{sec.key}__{rel.replace('/', '__')}"
                    entry["figures"].append({"name": rel, "src": f"{assets_rel}/{_copy(p, assets_dir, name)}",
                                             "svg": _svg_link(p, assets_dir, assets_rel, name)})
                elif p.suffix == ".tsv" and p.stat().st_size > MAX_TABLE_BYTES:
                    entry["tables"].append({"name": rel, "table": None, "error": "",
                                            "note": f"{p.stat().st_size / 1e6:.1f} MB, not shown: results/{folder}/{rel}"})
                elif p.suffix == ".tsv":
                    try:
                        entry["tables"].append({"name": rel, "table": table_view(compare.read_table(p),
                                                                                 highlight=ROW_FLAGS),
                                                "error": "", "note": ""})
                    except ValueError as exc:
                        entry["tables"].append({"name": rel, "table": None, "error": str(exc), "note": ""})
                elif p.suffix == ".json":
                    entry["records"].append({"name": rel, "pairs": _json_pairs(p)})
        sections.append(entry)
    context = {
        "title": f"Animal {animal}",
        "animal": prov,
        "metadata": meta,
        "validation": _validation_view(results_dir, animal),
        "traces": traces,
        "sections": sections,
    }
    html = environment().get_template("animal.html").render(**context)
    out_html.parent.mkdir(parents=True, exist_ok=True)
    out_html.write_text(html, encoding="utf-8")
    return out_html
