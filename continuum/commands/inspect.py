"""Inspect a results folder headless: list the fields and their ranges, write PNG pictures.

Reads RESULT_DIR/fields.pvd (written by `continuum bagnold` and the validation scripts),
prints each field with its range (vectors by magnitude) and writes, with pyvista off-screen,
velocity.png (magnitude with glyphs), pressure.png and I.png into RESULT_DIR (or --png-dir);
for a front (a steady moving-layer one, a two-phase one in any state) also
front_I_streamlines.png, the front coloured by I (the grains only, ψ > 1/2, for the two-phase
front) with streamlines in the front's frame.

example:  continuum inspect results/bagnold
"""
from __future__ import annotations

NAME = "inspect"
HELP = "print the fields of a results folder and write pyvista PNGs (off-screen)"


def add_arguments(p) -> None:
    p.add_argument("result_dir", metavar="RESULT_DIR", help="a results folder")
    p.add_argument("--png-dir", default=None, help="where to write the PNGs (default RESULT_DIR)")
    p.add_argument("--no-png", action="store_true", help="only print the fields")


def run(a) -> int:
    from pathlib import Path
    from continuum.errors import InputFileError
    from continuum.io import inspect as insp
    if not Path(a.result_dir).is_dir():
        raise InputFileError(f"{a.result_dir}: not a directory")
    grid = insp.load_fields(a.result_dir)
    print(f"{a.result_dir}/fields.pvd: {grid.n_points} points, {grid.n_cells} cells, "
          f"bounds x [{grid.bounds[0]:.4g}, {grid.bounds[1]:.4g}] m, "
          f"z [{grid.bounds[2]:.4g}, {grid.bounds[3]:.4g}] m")
    for name, (ncomp, lo, hi) in insp.field_ranges(grid).items():
        kind = "scalar" if ncomp == 1 else f"vector({ncomp}) magnitude"
        print(f"  {name:10s} {kind:20s} min {lo:.6g}  max {hi:.6g}")
    for line in insp.summary_lines(a.result_dir):
        print("  " + line)
    if not a.no_png:
        out = Path(a.png_dir or a.result_dir)
        out.mkdir(parents=True, exist_ok=True)
        for p in insp.render(grid, out):
            print(f"  wrote {p}")
        summ = Path(a.result_dir) / "summary.json"
        if summ.is_file():
            import json
            s = json.loads(summ.read_text())
            # a moving-layer front once steady; a two-phase front in whatever state (its
            # summary says which), where it has an H = 1/2 point
            if (s.get("steady") or s.get("case") == "front_twophase") and s.get("xi_half_m") is not None:
                print(f"  wrote {insp.render_front(grid, out, s['c'], s['h_inf'], s['xi_half_m'])}")
    return 0
