"""CSV tables: read with named columns (one-line errors), write with a header row.

Lines starting with '#' are comments. Only `continuum.io` writes files.
"""
from __future__ import annotations

import os

import numpy as np

from continuum.errors import InputFileError


def read_columns(path, required, optional=()):
    """Read a comma-separated file with a header; return {name: float array}."""
    if not os.path.isfile(path):
        raise InputFileError(f"{path}: no such file")
    with open(path, encoding="utf-8") as f:
        lines = [ln.strip() for ln in f if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise InputFileError(f"{path}: empty file (need a header with columns {', '.join(required)})")
    header = [c.strip() for c in lines[0].split(",")]
    missing = [c for c in required if c not in header]
    if missing:
        raise InputFileError(f"{path}: missing column(s) {', '.join(missing)} "
                             f"(header is: {', '.join(header)})")
    rows = []
    for n, ln in enumerate(lines[1:], start=2):
        cells = ln.split(",")
        if len(cells) != len(header):
            raise InputFileError(f"{path}: data row {n} has {len(cells)} fields, header has {len(header)}")
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            raise InputFileError(f"{path}: data row {n} is not numeric: {ln!r}") from None
    if not rows:
        raise InputFileError(f"{path}: no data rows")
    data = np.array(rows)
    if not np.all(np.isfinite(data)):
        raise InputFileError(f"{path}: non-finite value in the data")
    wanted = list(required) + [c for c in optional if c in header]
    return {c: data[:, header.index(c)] for c in wanted}


def write_columns(path, columns: dict, comments=()):
    """Write {name: array} as CSV with a header (17 significant digits), creating the folder."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    names = list(columns)
    data = np.column_stack([np.asarray(columns[c], dtype=float) for c in names])
    with open(path, "w", encoding="utf-8") as f:
        for c in comments:
            f.write(f"# {c}\n")
        f.write(",".join(names) + "\n")
        np.savetxt(f, data, delimiter=",", fmt="%.17g")


def write_json(path, data: dict):
    """Write a JSON summary (indented), creating the folder."""
    import json

    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        json.dump(data, f, indent=1, default=float)
        f.write("\n")
