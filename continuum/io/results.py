"""Results folders: ``results/<case>/`` with fields, ``profile.csv`` and ``summary.json``.

* ``fields.xdmf`` (+ ``.h5``) and ``fields.pvd`` (+ ``.vtu``, read by `continuum inspect`):
  velocity (m/s), pressure (Pa), I (-), eta (Pa s),
  gamma_dot (1/s) (the two-phase front adds velocity_front (m/s), psi (-) and phi (m):
  `FIELD_UNITS`), interpolated to degree-1 Lagrange on the mesh (in metres), for ParaView;
  the P1 interpolation makes the same file valid for dolfinx 0.5 and 0.9 (0.9's XDMF refuses
  P2 on a P1 mesh), and VTX/ADIOS2 is absent from Debian's 0.5.2.
* ``profile.csv``: columns ``z,u`` (m, m/s) at the sampling station, plus ``u_exact``.
* ``summary.json``: whatever dict the caller gives (parameters, DOFs, Newton report, errors,
  wall times, converged flag), written by rank 0 with numpy values made plain.

Everything collective (the XDMF file) is called on all ranks; text files are written by rank 0.
"""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

#: SI unit and the key of `BagnoldCase.scales` that converts each field
FIELD_UNITS = {"velocity": ("m/s", "velocity"), "pressure": ("Pa", "pressure"),
               "I": ("1", None), "eta": ("Pa s", "viscosity"),
               "gamma_dot": ("1/s", "strain_rate"),
               # the two-phase front's (`TwoPhaseFront.output_fields`)
               "velocity_front": ("m/s", "velocity"), "psi": ("1", None), "phi": ("m", "length")}


def prepare(outdir, comm) -> Path:
    out = Path(outdir)
    if comm.rank == 0:
        out.mkdir(parents=True, exist_ok=True)
    comm.barrier()
    return out


def write_fields(path, msh, fields: dict, scales: dict, t: float = 0.0,
                 comm=None) -> Path:
    """Write degree-1 ``fields`` (name → Function, nondimensional) in SI: ``path`` (XDMF) and
    the same with suffix ``.pvd`` (VTK, readable by pyvista without h5py)."""
    from continuum.fem.compat import VTKFile, XDMFFile
    comm = comm or msh.comm
    path = Path(path)
    x = msh.geometry.x
    x_saved = x.copy()
    saved = {}
    try:
        x[:] *= scales["length"]
        for name, f in fields.items():
            key = FIELD_UNITS.get(name, ("1", None))[1]
            saved[name] = f.x.array.copy()
            if key:
                f.x.array[:] *= scales[key]
        with XDMFFile(comm, str(path), "w") as xf:
            xf.write_mesh(msh)
            for f in fields.values():
                xf.write_function(f, t)
        with VTKFile(comm, str(path.with_suffix(".pvd")), "w") as vf:
            vf.write_function(list(fields.values()), t)
    finally:
        x[:] = x_saved
        for name, f in fields.items():
            if name in saved:
                f.x.array[:] = saved[name]
    return path


def write_profile(path, z, u, u_exact=None, comm=None) -> None:
    """``profile.csv`` with columns z, u (SI) [, u_exact]; rank 0 writes."""
    if comm is not None and comm.rank != 0:
        return
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["z", "u"] + (["u_exact"] if u_exact is not None else []))
        for i in range(len(z)):
            row = [f"{z[i]:.17g}", f"{u[i]:.17g}"]
            if u_exact is not None:
                row.append(f"{u_exact[i]:.17g}")
            w.writerow(row)


def write_table(path, columns: dict, comm=None) -> None:
    """A CSV of equal-length columns (name → sequence); rank 0 writes."""
    if comm is not None and comm.rank != 0:
        return
    names = list(columns)
    n = len(columns[names[0]])
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for i in range(n):
            w.writerow([f"{columns[k][i]:.17g}" if isinstance(columns[k][i], (float, np.floating))
                        else columns[k][i] for k in names])


def plain(obj):
    """JSON-safe copy: numpy scalars/arrays to Python, non-finite floats to strings."""
    if isinstance(obj, dict):
        return {str(k): plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return plain(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else str(v)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    return obj


def write_summary(path, summary: dict, comm=None) -> None:
    if comm is not None and comm.rank != 0:
        return
    with open(path, "w") as fh:
        json.dump(plain(summary), fh, indent=2, sort_keys=False)
        fh.write("\n")


def read_summary(path) -> dict:
    with open(path) as fh:
        return json.load(fh)


def read_profile(path) -> dict:
    """Columns of a profile.csv as numpy arrays."""
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {n: np.atleast_1d(data[n]) for n in data.dtype.names}
