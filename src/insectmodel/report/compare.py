"""Regenerated tables beside the thesis's published values, with differences and a stated tolerance.

A reference item of ``data/thesis_reference.yaml`` becomes a table (:func:`reference_frame`):

* ``{columns: [...], rows: {row: [values]}}`` - a printed table (Tables 2.1, 4.1, 5.1, ...);
* ``{name: {a: x, b: y}, ...}`` - named groups of values (the R² summaries: mean and sd);
* ``{name: x, ...}`` - named scalars (e.g. noise tolerances), one column ``value``.

A regenerated TSV is aligned with it by row and column labels (compared case-, space-, ``_``- and
``-``-insensitively; the first text column of the TSV holds the row labels).  A cell is *beyond
tolerance* when ``|regenerated - reference| > abs + rel * |reference|`` (numpy ``isclose`` convention).
Text cells (state names, formulas) must be equal after normalisation. Numbers printed with a comparator
or unit (``"< 70°"``, ``"105°"``) are compared as numbers.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from insectmodel import reference

META_KEYS = {"source", "description", "units", "columns", "rows", "fixed", "notes", "note", "pages", "page",
             "section", "unit"}
_NUMBER = re.compile(r"^\s*[<>≤≥~=]*\s*([-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?)\s*(°|%|deg|mm|mN|s|Hz)?\s*$")


@dataclass(frozen=True)
class Tolerance:
    rel: float
    abs: float
    why: str = ""

    def text(self) -> str:
        parts = []
        if self.abs:
            parts.append(f"{self.abs:g}")
        if self.rel:
            parts.append(f"{self.rel * 100:g} % of the reference")
        bound = " + ".join(parts) if parts else "0 (exact)"
        return f"|regenerated − reference| ≤ {bound}" + (f" ({self.why})" if self.why else "")


def tolerance_for(key: str, config: dict[str, Any] | None) -> Tolerance:
    """Tolerance of one item from the ``report.tolerances`` config section (``default`` as fallback)."""
    tol = ((config or {}).get("tolerances") or {})
    entry = tol.get(key, tol.get("default", {"rel": 0.0, "abs": 0.0}))
    return Tolerance(float(entry.get("rel", 0.0)), float(entry.get("abs", 0.0)), str(entry.get("why", "")))


def norm_label(x: Any) -> str:
    return re.sub(r"[\s_\-]+", "", str(x)).lower()


def as_number(x: Any) -> float | None:
    """A float for numbers and numeric strings like ``"< 70°"``; None for text and empty cells."""
    if x is None:
        return None
    if isinstance(x, bool):
        return None
    if isinstance(x, (int, float)):
        return None if (isinstance(x, float) and math.isnan(x)) else float(x)
    m = _NUMBER.match(str(x))
    return float(m.group(1)) if m else None


def reference_frame(key: str) -> pd.DataFrame | None:
    """The reference item ``key`` as a table, or None if it has no tabular form."""
    ref = reference.item(key)
    return frame_from_reference(ref)


CONTAINER_KEYS = {"legs", "values", "items"}  # grouping keys left out of row labels


def _flatten(node: Any, path: list[str], columns: list[str] | None, rows: dict[str, dict[str, Any]]) -> None:
    label = " ".join(path)
    if isinstance(node, dict) and "states" in node and "rows" in node:  # a transition table (Table 2.4)
        for signal, targets in node["rows"].items():
            for state, nxt in zip(node["states"], targets):
                rows[f"{label} {signal} {state}".strip()] = {"next_state": nxt}
        return
    if isinstance(node, dict):
        scalars = {k: v for k, v in node.items() if not isinstance(v, (dict, list))}
        nested = {k: v for k, v in node.items() if isinstance(v, (dict, list))}
        if scalars and not nested and path:
            rows[label] = dict(scalars)
            return
        for k, v in nested.items():
            _flatten(v, path if k in CONTAINER_KEYS else [*path, str(k)], columns, rows)
        return
    if isinstance(node, list) and columns and len(node) == len(columns) and path \
            and all(not isinstance(v, (dict, list)) for v in node):
        rows[label] = dict(zip(columns, node))


def frame_from_reference(ref: Any) -> pd.DataFrame | None:
    """A reference item as a table: printed tables (``columns`` + ``rows``), nested groups flattened to
    rows labelled by their path (``"front coxa"``, ``"middle_sideways ft_pos_ext FL"``), or named scalars."""
    if not isinstance(ref, dict):
        return None
    if "rows" in ref and "columns" in ref:
        rows = ref["rows"]
        if isinstance(rows, dict):
            df = pd.DataFrame.from_dict(rows, orient="index", columns=list(ref["columns"]), dtype=object)
        else:  # list of records
            df = pd.DataFrame(rows, columns=list(ref["columns"]), dtype=object)
            df = df.set_index(df.columns[0])
        df.index = [str(i) for i in df.index]
        extra = {k: v for k, v in ref.items() if k not in META_KEYS and isinstance(v, list)
                 and len(v) == len(df.columns) and all(not isinstance(x, (dict, list)) for x in v)}
        for k, v in extra.items():  # e.g. Table 4.1's fold-variation row
            df.loc[str(k)] = v
        return df
    body = {k: v for k, v in ref.items() if k not in META_KEYS}
    rows: dict[str, dict[str, Any]] = {}
    _flatten(body, [], ref.get("columns"), rows)
    if rows:
        columns: list[str] = []
        for r in rows.values():
            columns += [c for c in r if c not in columns]
        df = pd.DataFrame([[r.get(c, "") for c in columns] for r in rows.values()], index=list(rows),
                          columns=columns, dtype=object)
        return df
    scalars = {k: v for k, v in body.items() if not isinstance(v, (dict, list))}
    if scalars:
        return pd.DataFrame({"value": list(scalars.values())}, index=[str(k) for k in scalars], dtype=object)
    return None


def read_table(path: Path | str) -> pd.DataFrame:
    """A regenerated TSV, with its first text column as row labels."""
    path = Path(path)
    try:
        df = pd.read_csv(path, sep="\t", dtype=object, keep_default_na=False)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: cannot be read as a tab-separated table ({exc})") from exc
    return df


UNIT_SUFFIXES = ("mm", "mg", "mn", "s", "hz", "pct", "percent", "deg", "rel", "un", "ms", "mm_s", "1")


def _is_text_column(values: list) -> bool:
    return any(as_number(v) is None for v in values if str(v) != "")


def indexed(df: pd.DataFrame, ref: pd.DataFrame | None = None) -> pd.DataFrame:
    """Row labels from the leading text columns (e.g. ``leg`` + ``segment`` -> ``"front coxa"``) that are
    not reference columns; the labels are joined with a space."""
    ref_cols = {norm_label(c) for c in ref.columns} if ref is not None else set()
    keys = []
    for col in df.columns:
        if norm_label(col) in ref_cols or not _is_text_column(df[col].tolist()):
            break
        keys.append(col)
    if not keys:
        return df
    out = df.drop(columns=keys)
    out.index = [" ".join(str(v) for v in vals) for vals in df[keys].itertuples(index=False)]
    return out


def match_column(ref_col: str, columns: list) -> Any:
    """The regenerated column for a reference column: same label, or the label plus a unit suffix
    (``length`` -> ``length_mm``)."""
    by_norm = {norm_label(c): c for c in columns}
    n = norm_label(ref_col)
    if n in by_norm:
        return by_norm[n]
    for suffix in UNIT_SUFFIXES:
        if n + norm_label(suffix) in by_norm:
            return by_norm[n + norm_label(suffix)]
    return None


@dataclass
class Cell:
    regenerated: Any
    reference: Any
    diff: float | None = None
    rel: float | None = None
    status: str = "ok"  # ok | beyond | absent | text-ok | text-differs | empty

    @property
    def beyond(self) -> bool:
        return self.status in ("beyond", "absent", "text-differs")


@dataclass
class Comparison:
    key: str
    tolerance: Tolerance
    rows: list[str] = field(default_factory=list)
    columns: list[str] = field(default_factory=list)
    cells: list[list[Cell]] = field(default_factory=list)
    unmatched_rows: list[str] = field(default_factory=list)  # reference rows without a regenerated row
    extra_rows: list[str] = field(default_factory=list)  # regenerated rows without a reference row
    unmatched_columns: list[str] = field(default_factory=list)
    note: str = ""
    pairs: dict[str, list[str]] | None = None  # for compare="pairs"

    @property
    def n_compared(self) -> int:
        return sum(1 for row in self.cells for c in row if c.status != "empty")

    @property
    def n_beyond(self) -> int:
        return sum(1 for row in self.cells for c in row if c.beyond)

    @property
    def ok(self) -> bool:
        if self.pairs is not None:
            return not self.pairs["missing"] and not self.pairs["extra"]
        return self.n_compared > 0 and self.n_beyond == 0


def compare_cell(regen: Any, ref: Any, tol: Tolerance) -> Cell:
    r_num, g_num = as_number(ref), as_number(regen)
    if ref is None or (isinstance(ref, str) and ref.strip() == ""):
        return Cell(regen, ref, status="empty")
    if regen is None or (isinstance(regen, str) and regen.strip() == ""):
        return Cell(regen, ref, status="absent")
    if r_num is not None and g_num is not None:
        diff = g_num - r_num
        rel = diff / abs(r_num) if r_num != 0 else None
        beyond = abs(diff) > tol.abs + tol.rel * abs(r_num)
        return Cell(regen, ref, diff, rel, "beyond" if beyond else "ok")
    same = norm_label(regen) == norm_label(ref)
    return Cell(regen, ref, status="text-ok" if same else "text-differs")


def compare_table(key: str, regenerated: pd.DataFrame, ref: pd.DataFrame, tol: Tolerance) -> Comparison:
    """Align a regenerated table with the reference table cell by cell."""
    if list(ref.columns) == ["value"] and match_column("value", list(regenerated.columns)) is None \
            and len(regenerated) == 1:  # a one-row table of named scalars: one row per name
        regenerated = pd.DataFrame({"name": [str(c) for c in regenerated.columns],
                                    "value": regenerated.iloc[0].tolist()}, dtype=object)
    reg = indexed(regenerated, ref)
    reg_rows = {norm_label(r): r for r in reg.index}
    reg_cols = {norm_label(c): match_column(c, list(reg.columns)) for c in ref.columns}
    reg_cols = {k: v for k, v in reg_cols.items() if v is not None}
    cmp = Comparison(key, tol, rows=[str(r) for r in ref.index], columns=[str(c) for c in ref.columns])
    cmp.unmatched_columns = [c for c in cmp.columns if norm_label(c) not in reg_cols]
    matched: set[str] = set()
    for r in ref.index:
        row_cells = []
        reg_r = reg_rows.get(norm_label(r))
        if reg_r is None:  # "trunk" matches a unique "head_thorax_abdomen trunk"
            ends = [v for k, v in reg_rows.items() if k.endswith(norm_label(r))]
            reg_r = ends[0] if len(ends) == 1 else None
        if reg_r is not None:
            matched.add(str(reg_r))
        if reg_r is None:
            cmp.unmatched_rows.append(str(r))
        for c in ref.columns:
            ref_v = ref.loc[r, c]
            reg_c = reg_cols.get(norm_label(c))
            if reg_r is None or reg_c is None:
                cell = compare_cell(None, ref_v, tol)
            else:
                v = reg.loc[reg_r, reg_c]
                if isinstance(v, pd.Series):  # duplicated labels: take the first
                    v = v.iloc[0]
                cell = compare_cell(v, ref_v, tol)
            row_cells.append(cell)
        cmp.cells.append(row_cells)
    cmp.extra_rows = [str(r) for r in reg.index if str(r) not in matched]
    if cmp.unmatched_rows and len(cmp.unmatched_rows) == len(cmp.rows):
        cmp.note = ("no row of the regenerated table matches a reference row; regenerated rows: "
                    + ", ".join(map(str, reg.index[:12])))
    return cmp


def _pair_key(a: str, b: str) -> tuple[str, str]:
    return tuple(sorted((norm_label(a), norm_label(b))))  # type: ignore[return-value]


def compare_pairs(key: str, regenerated: pd.DataFrame, ref_item: dict[str, Any], tol: Tolerance) -> Comparison:
    """Significant parameter pairs found vs the thesis's (``significant_pairs``, ``alpha``)."""
    cols = {norm_label(c): c for c in regenerated.columns}
    text_cols = [c for c in regenerated.columns
                 if any(as_number(v) is None for v in regenerated[c].tolist() if str(v) != "")]
    name_cols = [c for c in text_cols if norm_label(c) not in ("significant",)][:2]
    if len(name_cols) < 2:
        raise ValueError(f"{key}: the regenerated table needs two columns naming the parameters of each pair; "
                         f"columns are {list(regenerated.columns)}")
    if "significant" in cols:
        sig = regenerated[cols["significant"]].astype(str).str.strip().str.lower().isin(["true", "1", "yes"])
    else:
        pcol = next((cols[k] for k in ("p", "pvalue", "pval", "p_value") if k in cols), None)
        if pcol is None:
            raise ValueError(f"{key}: the regenerated table needs a 'significant' or a 'p' column")
        sig = pd.to_numeric(regenerated[pcol], errors="coerce") < float(ref_item["alpha"])
    found = {_pair_key(a, b): f"{a}–{b}" for a, b, s in
             zip(regenerated[name_cols[0]], regenerated[name_cols[1]], sig) if s}
    published = {_pair_key(a, b): f"{a}–{b}" for a, b in ref_item["significant_pairs"]}
    cmp = Comparison(key, tol)
    cmp.pairs = {
        "matched": [published[k] for k in sorted(published) if k in found],
        "missing": [published[k] for k in sorted(published) if k not in found],
        "extra": [found[k] for k in sorted(found) if k not in published],
    }
    cmp.note = (f"significant at alpha = {ref_item['alpha']} (Spearman): "
                f"{len(cmp.pairs['matched'])} of {len(published)} published pairs found, "
                f"{len(cmp.pairs['extra'])} further pair(s)")
    return cmp


def compare_keyed(key: str, regenerated: pd.DataFrame, ref_item: dict[str, Any], spec: Any,
                  tol: Tolerance) -> Comparison:
    """Each row's ``spec.value_column`` against the published scalar named for its ``spec.key_column``
    (e.g. the tolerated noise level per condition and noise kind against the thesis's 5 % / 50 %)."""
    need = [spec.key_column, spec.value_column, *spec.label_columns]
    lacking = [c for c in need if c not in regenerated.columns]
    if lacking:
        raise ValueError(f"{key}: the regenerated table lacks column(s) {lacking}; columns are "
                         f"{list(regenerated.columns)}")
    fields = dict(spec.ref_fields)

    def lookup(path: str) -> Any:  # "a.b.0": nested mappings and lists of the reference item
        node: Any = ref_item
        for part in path.split("."):
            node = node[int(part)] if isinstance(node, list) else node[part]
        return node

    cmp = Comparison(key, tol, columns=[spec.value_column])
    for _, row in regenerated.iterrows():
        field_name = fields.get(str(row[spec.key_column]))
        label = " ".join(str(row[c]) for c in spec.label_columns)
        if field_name is None:
            cmp.extra_rows.append(label)
            continue
        cmp.rows.append(label)
        cmp.cells.append([compare_cell(row[spec.value_column], lookup(field_name), tol)])
    return cmp


def compare_item(key: str, mode: str, table_path: Path | str, ref_key: str, tol: Tolerance,
                 keyed: Any = None) -> Comparison:
    """Compare one regenerated table file with its reference item."""
    regenerated = read_table(table_path)
    if mode == "pairs":
        return compare_pairs(key, regenerated, reference.item(ref_key), tol)
    if mode == "keyed":
        return compare_keyed(key, regenerated, reference.item(ref_key), keyed, tol)
    ref = reference_frame(ref_key)
    if ref is None:
        cmp = Comparison(key, tol)
        cmp.note = f"reference item {ref_key!r} has no tabular form; shown as published"
        return cmp
    return compare_table(key, regenerated, ref, tol)
