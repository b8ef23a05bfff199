"""Partition-independent checkpoints of FEM Functions.

The partition of the same mesh, and so each rank's local numbering, differs from run to run on
several ranks (measured with dolfinx 0.5.2: `mesh.create_rectangle` on 2 ranks gave three
different splits in four runs), so local arrays cannot simply be written and read back. Here
each rank writes the values of the degrees of freedom it owns with a key that does not depend
on the partition:

* a node of a continuous space: its coordinates (x, z, -1);
* a degree of freedom of a discontinuous space (each belongs to one cell): the midpoint of its
  cell and its index in the cell (x_c, z_c, j).

A resume, on any number of ranks, reads every part and takes its local (owned and ghost)
values by key. For a moving mesh, the geometry must first be put back where it was when the
checkpoint was written (the keys are the current coordinates).

A checkpoint of another tensor-product mesh covering this one can be read by interpolation
(`remap_groups`): the nodes of a continuous Lagrange space on a grid of axis-aligned cells form
the tensor grid of their own coordinates, so the values are linear in each direction between
the old nodes (exact for Q1 fields, second order for Q2).

A group is (name, V, m): V a collapsed (non-mixed) space and m the indices, nodes × block size,
of its values in the parent Function's array (the map of `W.sub(i).collapse()`, or
arange(n·bs) for a plain space).
"""
from __future__ import annotations

import numpy as np
from mpi4py import MPI

from continuum.errors import ParameterError
from continuum.fem import compat

_ROUND = 9     # decimals of the keys (coordinates in units of h∞: nodes are ≥ 1e-3 apart)


def mixed_groups(W, name: str, n_sub: int = 2) -> list:
    """One group per sub-space of a mixed space (velocity, pressure)."""
    out = []
    for i in range(n_sub):
        Vi, m = W.sub(i).collapse()
        out.append((f"{name}{i}", Vi, np.asarray(m).reshape(-1, Vi.dofmap.index_map_bs)))
    return out


def plain_group(V, name: str) -> tuple:
    """The group of a plain (possibly blocked) space."""
    bs = V.dofmap.index_map_bs
    n = V.dofmap.index_map.size_local + V.dofmap.index_map.num_ghosts
    return (name, V, np.arange(n * bs).reshape(-1, bs))


def _keys(V) -> np.ndarray:
    """(local nodes, 3) partition-independent keys of V's nodes (owned and ghost)."""
    msh = V.mesh
    cd = compat.cell_dofs(V)
    n_nodes = V.dofmap.index_map.size_local + V.dofmap.index_map.num_ghosts
    counts = np.bincount(cd.ravel(), minlength=n_nodes)
    keys = np.full((n_nodes, 3), np.nan)
    if counts.max() <= 1:              # discontinuous: each node in one cell
        x = msh.geometry.x[:, :2]
        mid = x[compat.geometry_dofmap(msh)].mean(axis=1)
        j = np.broadcast_to(np.arange(cd.shape[1]), cd.shape)
        keys[cd.ravel(), :2] = np.repeat(mid, cd.shape[1], axis=0)
        keys[cd.ravel(), 2] = j.ravel()
    else:
        keys[:, :2] = V.tabulate_dof_coordinates()[:n_nodes, :2]
        keys[:, 2] = -1.0
    return np.round(keys, _ROUND)


def save_groups(groups, arrays: dict) -> dict:
    """npz entries of this rank's owned values: ``arrays`` maps a group name to
    {field: the parent Function's array}."""
    out = {}
    for name, V, m in groups:
        n_own = V.dofmap.index_map.size_local
        out[f"{name}__keys"] = _keys(V)[:n_own]
        for field, arr in arrays[name].items():
            out[f"{name}__{field}"] = np.asarray(arr)[m[:n_own]]
    return out


def load_groups(groups, arrays: dict, parts, where: str) -> None:
    """Fill ``arrays`` (name → {field: array to fill in place}) from the npz ``parts`` of
    every rank; raises ParameterError naming ``where`` if a node is missing."""
    for name, V, m in groups:
        K = np.concatenate([z[f"{name}__keys"] for z in parts])
        index = {tuple(k): i for i, k in enumerate(K)}
        mine = _keys(V)
        rows = np.array([index.get(tuple(k), -1) for k in mine])
        if len(index) != len(K) or np.any(rows < 0):
            raise ParameterError("resume", where, "a checkpoint of the same mesh and settings",
                                 f"{int(np.sum(rows < 0))} of this mesh's {len(mine)} local nodes "
                                 f"({name}) are not in it")
        for field, arr in arrays[name].items():
            vals = np.concatenate([z[f"{name}__{field}"] for z in parts])
            arr[m] = vals[rows]


def remap_groups(groups, arrays: dict, parts, where: str, extend_upstream: bool = False,
                 extend_top: bool = False) -> None:
    """Fill ``arrays`` like `load_groups`, from the checkpoint of another tensor-product mesh:
    each local node takes the bilinear interpolant of the old nodal values (the old nodes of each
    continuous space form the tensor grid of their coordinates). Raises ParameterError naming
    ``where`` if the old nodes are not a full tensor grid or do not cover this mesh.
    ``extend_upstream``: this mesh may reach further upstream (smaller ξ) than the old one; the
    nodes there take the old inflow column's values (a uniform layer continued upstream).
    ``extend_top``: this mesh may reach higher than the old one; the nodes above take the old top
    row's values (the caller decides what the new layer holds)."""
    from scipy.interpolate import RegularGridInterpolator

    for name, V, m in groups:
        K = np.concatenate([z[f"{name}__keys"] for z in parts])
        if np.any(K[:, 2] != -1.0):
            raise ParameterError("remap", where, "a checkpoint of continuous spaces",
                                 f"({name} is discontinuous)")
        ux, ix = np.unique(K[:, 0], return_inverse=True)
        uz, iz = np.unique(K[:, 1], return_inverse=True)
        if len(K) != len(ux) * len(uz):
            raise ParameterError("remap", where, "a checkpoint of a tensor-product mesh",
                                 f"({name}: {len(K)} nodes on a {len(ux)} x {len(uz)} grid)")
        mine = _keys(V)[:, :2]
        # the domain's extent, not this rank's part: every rank must raise, or none (a rank that
        # went on would wait in the next collective call)
        comm = V.mesh.comm
        lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
        if len(mine):
            lo, hi = mine.min(axis=0), mine.max(axis=0)
        lo = np.array([comm.allreduce(float(v), op=MPI.MIN) for v in lo])
        hi = np.array([comm.allreduce(float(v), op=MPI.MAX) for v in hi])
        tol = 1e-9
        if ((lo[0] < ux[0] - tol and not extend_upstream) or hi[0] > ux[-1] + tol or lo[1] < uz[0] - tol
                or (hi[1] > uz[-1] + tol and not extend_top)):
            raise ParameterError("remap", where, f"a checkpoint whose mesh covers [{lo[0]:g}, {hi[0]:g}] "
                                 f"x [{lo[1]:g}, {hi[1]:g}]",
                                 f"(it covers [{ux[0]:g}, {ux[-1]:g}] x [{uz[0]:g}, {uz[-1]:g}])")
        pts = np.clip(mine, [ux[0], uz[0]], [ux[-1], uz[-1]])
        for field, arr in arrays[name].items():
            vals = np.concatenate([z[f"{name}__{field}"] for z in parts])
            grid = np.empty((len(ux), len(uz)) + vals.shape[1:])
            grid[ix, iz] = vals
            arr[m] = RegularGridInterpolator((ux, uz), grid)(pts).reshape(m.shape)
