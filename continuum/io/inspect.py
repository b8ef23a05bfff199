"""Headless inspection of a results folder: field ranges and pyvista pictures (off-screen).

`load_fields` reads ``fields.pvd`` (the last time step; VTK, so no h5py is needed) and returns a pyvista
grid whose point data are the fields; `field_ranges` gives min/max (of the magnitude, for
vectors); `render` writes PNGs: velocity magnitude with glyphs, pressure, I. Nothing here
needs dolfinx or a display.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from continuum.errors import InputFileError

_BAR = {"vertical": True, "position_x": 0.88, "position_y": 0.1, "height": 0.8,
        "width": 0.05}
PICTURES = {"velocity": "velocity.png", "pressure": "pressure.png", "I": "I.png"}


def _pieces(pvd: Path) -> list[Path]:
    """The .vtu files of the last step of a .pvd written by dolfinx's VTKFile.

    dolfinx 0.5.2 lists each piece once per function in the .pvtu: duplicates are dropped.
    """
    import xml.etree.ElementTree as ET
    steps = ET.parse(pvd).getroot().iter("DataSet")
    last = None
    for ds in steps:
        if last is None or float(ds.get("timestep", 0)) >= float(last.get("timestep", 0)):
            last = ds
    if last is None:
        raise InputFileError(f"{pvd}: no time step")
    f = pvd.parent / last.get("file")
    if f.suffix == ".vtu":
        return [f]
    srcs = [p.get("Source") for p in ET.parse(f).getroot().iter("Piece")]
    return [pvd.parent / s for s in dict.fromkeys(srcs)]


def load_fields(result_dir):
    """pyvista UnstructuredGrid with the point data of the last step of ``fields.pvd``."""
    import pyvista as pv
    path = Path(result_dir) / "fields.pvd"
    if not path.is_file():
        raise InputFileError(f"{path}: no such file (not a results folder?)")
    try:
        blocks = []
        for piece in _pieces(path):
            g = pv.read(str(piece))
            ghost = g.cell_data.get("vtkGhostType")
            if ghost is not None and np.any(ghost):
                g = g.extract_cells(np.flatnonzero(np.asarray(ghost) == 0))
            blocks.append(g)
        if len(blocks) > 1:  # pieces share their interface points (to round-off)
            size = max(b.length for b in blocks)
            grid = pv.MultiBlock(blocks).combine(merge_points=True, tolerance=1e-10 * size)
        else:
            grid = blocks[0]
    except InputFileError:
        raise
    except Exception as e:  # vtk/xml raise many types on a malformed file
        raise InputFileError(f"{path}: cannot read ({type(e).__name__}: {e})") from None
    if grid.n_points == 0:
        raise InputFileError(f"{path}: no points")
    for name in ("vtkOriginalPointIds", "vtkGhostType", "vtkOriginalCellIds"):
        for data in (grid.point_data, grid.cell_data):
            if name in data:
                del data[name]
    return grid


def field_ranges(grid) -> dict:
    """name → (components, min, max); vectors by magnitude."""
    out = {}
    for name in grid.point_data.keys():
        a = np.asarray(grid.point_data[name])
        v = np.linalg.norm(a, axis=1) if a.ndim == 2 else a
        out[name] = (1 if a.ndim == 1 else a.shape[1], float(np.min(v)), float(np.max(v)))
    return out


def _grains_clim(g, name: str):
    """The colour range of ``name`` over the grains' nodes (ψ > 1/2) up to its 95th percentile:
    at the surface p₊ -> 0 and I grows without bound (None: no grains)."""
    v = np.asarray(g.point_data[name])[np.asarray(g.point_data["psi"]) > 0.5]
    return [float(v.min()), float(np.quantile(v, 0.95))] if v.size else None


def render(grid, out_dir, window=(1600, 600)) -> list[Path]:
    """Write the PNG pictures of PICTURES into ``out_dir``; returns their paths."""
    import pyvista as pv
    pv.OFF_SCREEN = True
    out_dir = Path(out_dir)
    written = []
    names = set(grid.point_data.keys())
    for field, fname in PICTURES.items():
        if field not in names:
            continue
        pl = pv.Plotter(off_screen=True, window_size=list(window))
        if field == "velocity":
            mag = np.linalg.norm(grid.point_data["velocity"], axis=1)
            g = grid.copy()
            g.point_data["|u| (m/s)"] = mag
            pl.add_mesh(g, scalars="|u| (m/s)", cmap="viridis", scalar_bar_args=_BAR)
            rng = np.random.default_rng(0)  # a scatter of 150 arrows
            pick = np.sort(rng.choice(g.n_points, size=min(150, g.n_points), replace=False))
            sub = pv.PolyData(g.points[pick])
            sub.point_data["velocity"] = g.point_data["velocity"][pick]
            size = 0.04 * (g.bounds[1] - g.bounds[0]) / max(mag.max(), 1e-300)
            pl.add_mesh(sub.glyph(orient="velocity", scale="velocity", factor=size),
                        color="white")
        else:
            label = {"pressure": "p (Pa)", "I": "I"}[field]
            g = grid.copy()
            g.point_data[label] = np.asarray(grid.point_data[field])
            clim = None
            if field == "I" and "psi" in names:
                # the two-phase front's: I of the grains (ψ > 1/2), the light fluid grey
                clim = _grains_clim(g, label)
                pl.add_mesh(g.clip_scalar(scalars="psi", value=0.5, invert=True), color="lightgrey")
                g = g.clip_scalar(scalars="psi", value=0.5, invert=False)
            pl.add_mesh(g, scalars=label, cmap="plasma", clim=clim, scalar_bar_args=_BAR)
        pl.view_xy()
        try:
            pl.camera.tight(padding=0.12, view="xy")
        except (AttributeError, TypeError):  # older pyvista
            pl.reset_camera()
        pl.add_text(field + (" of the grains (psi > 1/2; colours saturate at its 95th percentile)"
                             if field == "I" and "psi" in names else ""), font_size=10)
        path = out_dir / fname
        pl.screenshot(str(path))
        pl.close()
        written.append(path)
    return written


def summary_lines(result_dir) -> list[str]:
    """A few lines of summary.json, if present."""
    p = Path(result_dir) / "summary.json"
    if not p.is_file():
        return []
    s = json.loads(p.read_text())
    if s.get("case") == "front_twophase":    # a two-phase front run (continuum.fem.twophase_run)
        crit = s.get("criteria") or {}
        lines = [f"steady: {s.get('steady')} (failed: {', '.join(k for k, v in crit.items() if not v) or 'none'}), "
                 f"t = {s.get('t')}, {s.get('steps')} steps, interface speed/c = {s.get('kinematic_residual')}, "
                 f"mass error = {s.get('mass_error')}, c = {s.get('c')} m/s, Fr = {s.get('froude')}, "
                 f"{s.get('dofs')} dofs"]
        out = s.get("grain_outflow")
        if out:     # where the grains went (only the inflow's edge may carry them)
            lines.append(f"grain volume out since t = {out.get('since_t')}: "
                         + ", ".join(f"{k} {v:.3g}" for k, v in out.items() if k != "since_t"))
        if s.get("failure"):
            lines.append(f"failure: {s['failure']}")
        return lines
    if "steady" in s:    # a travelling-front run
        lines = [f"steady: {s.get('steady')} ({s.get('steady_criterion')}), |u.n|/c = {s.get('kinematic_residual')}, "
                 f"flux spread = {s.get('flux_nonuniformity')}, mass error = {s.get('mass_error')}, "
                 f"c = {s.get('c')} m/s, Fr = {s.get('froude')}, {s.get('dofs')} dofs"]
        if s.get("failure"):
            lines.append(f"failure: {s['failure']}")
        return lines
    lines = [f"converged: {s.get('converged')}"]
    if "mesh" in s:
        m = s["mesh"]
        lines.append(f"mesh: {m.get('nx')}x{m.get('nz')} {m.get('elements')}, "
                     f"{m.get('dofs')} dofs, {m.get('ranks')} rank(s)")
    if "errors" in s:
        e = s["errors"]
        lines.append(f"profile rel. L2 error: {e.get('profile_rel_L2')}, alpha: {e.get('alpha')}")
    return lines


def render_front(grid, out_dir, c: float, h_inf: float, xi_half: float, window=(1600, 700),
                 span=(-12.0, 6.0), stretch: float = 4.0) -> Path:
    """front_I_streamlines.png: the front region ξ - ξ(H = 1/2) in ``span`` (units h∞), heights
    stretched by ``stretch``, coloured by I, with streamlines of the velocity in the front's
    frame (lab velocity - c, or the grid's ``velocity_front``): the surface flow overrunning the
    front and turning at the toe. A grid with the grain fraction ``psi`` (the two-phase front's)
    is coloured by I only where ψ > 1/2 (the grains: I means nothing in the light fluid, where
    the pressure vanishes), the light fluid grey."""
    import pyvista as pv
    pv.OFF_SCREEN = True
    g = grid.clip_box([xi_half + span[0] * h_inf, xi_half + span[1] * h_inf, -1.0, 1.0, -1.0, 1.0],
                      invert=False)
    g = g.cast_to_unstructured_grid()
    pts = np.array(g.points)
    pts[:, 1] *= stretch
    g.points = pts
    if "velocity_front" in g.point_data:
        rel = np.array(g.point_data["velocity_front"])
    else:
        rel = np.array(g.point_data["velocity"])
        rel[:, 0] -= c
    rel[:, 1] *= stretch
    g.point_data["u - c (front frame)"] = rel
    g.point_data["I"] = np.asarray(g.point_data["I"])
    zmax = g.bounds[3]
    seeds = pv.Line((g.bounds[0] + 0.02 * (g.bounds[1] - g.bounds[0]), 0.05 * zmax, 0.0),
                    (g.bounds[0] + 0.02 * (g.bounds[1] - g.bounds[0]), 0.95 * zmax, 0.0), resolution=14)
    seeds2 = pv.Line((xi_half + 2.0 * h_inf, 0.05 * zmax, 0.0), (xi_half + 2.0 * h_inf, 0.5 * zmax, 0.0),
                     resolution=6)
    pl = pv.Plotter(off_screen=True, window_size=list(window))
    grains = "psi" in g.point_data
    if grains:
        pl.add_mesh(g.clip_scalar(scalars="psi", value=0.5, invert=True), color="lightgrey")
        pl.add_mesh(g.clip_scalar(scalars="psi", value=0.5, invert=False), scalars="I", cmap="plasma",
                    clim=_grains_clim(g, "I"), scalar_bar_args=_BAR)
    else:
        pl.add_mesh(g, scalars="I", cmap="plasma", scalar_bar_args=_BAR)
    for sd in (seeds, seeds2):
        try:
            kw = dict(vectors="u - c (front frame)", integration_direction="both",
                      initial_step_length=0.2, max_steps=20000)
            try:
                st = g.streamlines_from_source(sd, max_length=4.0 * (g.bounds[1] - g.bounds[0]), **kw)
            except TypeError:    # pyvista before max_length
                st = g.streamlines_from_source(sd, max_time=4.0 * (g.bounds[1] - g.bounds[0]), **kw)
            if st.n_points:
                pl.add_mesh(st, color="white", line_width=1.5)
        except (ValueError, RuntimeError) as e:   # the picture stays, without these lines
            print(f"  (streamlines skipped: {e})")
    pl.view_xy()
    try:
        pl.camera.tight(padding=0.05, view="xy")
    except (AttributeError, TypeError):
        pl.reset_camera()
    # (the colours saturate at the grains' 95th percentile of I: said, not hidden)
    pl.add_text(f"I{' of the grains (psi > 1/2; colours saturate at its 95th percentile)' if grains else ''}"
                f", streamlines of u - c; heights x{stretch:g}", font_size=10)
    path = Path(out_dir) / "front_I_streamlines.png"
    pl.screenshot(str(path))
    pl.close()
    return path
