"""The one module that knows which DOLFINx is installed (0.5.2 on Debian 12, 0.9.0 on Debian 13).

Every DOLFINx call whose signature or name differs between 0.5 and 0.9 goes through a function
here (see ``../shared/dolfinx-api-0.5-vs-0.9.md``); the rest of ``continuum.fem`` calls only
the API common to both. Branches test ``DOLFINX_VERSION``, never ``hasattr`` chains spread
over the code.
"""
from __future__ import annotations

import numpy as np
import ufl
import dolfinx
from dolfinx import fem, geometry, mesh
import dolfinx.fem.petsc  # noqa: F401  (explicit in 0.9, automatic in 0.5)
import dolfinx.nls.petsc  # noqa: F401
from dolfinx.io import VTKFile, XDMFFile  # noqa: F401  (same in both)
from mpi4py import MPI
from petsc4py import PETSc

DOLFINX_VERSION = tuple(int(p) for p in dolfinx.__version__.split(".")[:2])
NEW_API = DOLFINX_VERSION >= (0, 9)
if DOLFINX_VERSION >= (0, 10):  # io.gmsh, SNES NonlinearProblem, properties: not supported
    raise ImportError(f"continuum.fem supports dolfinx 0.5-0.9, found {dolfinx.__version__}")

ScalarType = PETSc.ScalarType

# PETSc >= 3.20 (Debian 13's 3.22) computes GMRES's multiple dot products and updates (VecMDot,
# VecMAXPY) with BLAS gemv, whose last bits vary with where the vectors sit in memory: two
# identical serial runs of the front then differed by 1e-16 from the first GMRES-lagged Newton
# iteration on (measured by varying PYTHONHASHSEED, which moves the allocations; with gemv off,
# or on 3.18's loops, every run gives the same bits, and a resumed run the uninterrupted one's:
# docs/numerics.md). Set before any vector is made; a user's own setting wins
PETSC_VERSION = PETSc.Sys.getVersion()
if PETSC_VERSION >= (3, 20, 0):
    _opts = PETSc.Options()
    for _key in ("vec_mdot_use_gemv", "vec_maxpy_use_gemv"):
        if not _opts.hasName(_key):
            _opts[_key] = 0
        _opts.getBool(_key)   # read once: a process without GMRES warns of it otherwise


def has_adios2() -> bool:
    """Whether VTXWriter (ADIOS2) is available (False on Debian 12's 0.5.2)."""
    if NEW_API:
        return bool(getattr(dolfinx, "has_adios2", False))
    return bool(dolfinx.cpp.common.has_adios2)


# ---------------------------------------------------------------- meshes
def cell_name(msh) -> str:
    """'triangle' or 'quadrilateral' (basix/ufl cell name of the mesh)."""
    return msh.topology.cell_name()


def gmsh_to_mesh(model, comm: MPI.Comm, rank: int = 0, gdim: int = 2):
    """(mesh, cell_tags, facet_tags) from a gmsh model built on ``rank``, distributed to all.

    Ghosting by shared facet in both versions (0.9's default is none in parallel).
    """
    from dolfinx.io import gmshio
    if NEW_API:
        part = mesh.create_cell_partitioner(mesh.GhostMode.shared_facet)
        return gmshio.model_to_mesh(model, comm, rank, gdim=gdim, partitioner=part)
    return gmshio.model_to_mesh(model, comm, rank, gdim=gdim)


def meshtags(msh, dim: int, entities, values):
    """Mesh tags with sorted unique ``entities`` (required by both versions)."""
    entities = np.asarray(entities, dtype=np.int32)
    values = np.asarray(values, dtype=np.int32)
    order = np.argsort(entities)
    return mesh.meshtags(msh, dim, entities[order], values[order])


def geometry_dofmap(msh) -> np.ndarray:
    """Cell → geometry-node indices as a 2-D array."""
    dm = msh.geometry.dofmap
    if NEW_API:
        return np.asarray(dm)
    n = dm.num_nodes
    return dm.array.reshape(n, -1) if n else dm.array.reshape(0, 0)


def cell_dofs(V) -> np.ndarray:
    """Cell → dof indices of a (scalar) space as a 2-D array (owned and ghost cells)."""
    dm = V.dofmap.list
    if NEW_API:
        return np.asarray(dm)
    return dm.array.reshape(-1, V.dofmap.dof_layout.num_dofs)


def num_owned_cells(msh) -> int:
    return msh.topology.index_map(msh.topology.dim).size_local


# ---------------------------------------------------------------- spaces
def taylor_hood_space(msh, degree: int = 2, pressure: str = "continuous"):
    """Mixed space: velocity Lagrange ``degree`` vector; pressure Lagrange ``degree - 1``
    (Taylor–Hood, ``pressure="continuous"``) or discontinuous P_{degree-1} on each quadrilateral
    (``"discontinuous"``: the Q2–P1disc pair, inf-sup stable and mass-conservative cell by cell,
    since the constants are in the pressure space)."""
    cell = cell_name(msh)
    gdim = msh.geometry.dim
    if pressure not in ("continuous", "discontinuous"):
        raise ValueError(f"taylor_hood_space: pressure {pressure!r}")
    family = "Lagrange" if pressure == "continuous" else "DPC"
    if NEW_API:
        import basix.ufl
        el = basix.ufl.mixed_element([
            basix.ufl.element("Lagrange", cell, degree, shape=(gdim,)),
            basix.ufl.element(family, cell, degree - 1)])
        return fem.functionspace(msh, el)
    el = ufl.MixedElement([ufl.VectorElement("Lagrange", msh.ufl_cell(), degree),
                           ufl.FiniteElement(family, msh.ufl_cell(), degree - 1)])
    return fem.FunctionSpace(msh, el)


def discontinuous_space(msh, degree: int = 0):
    """Discontinuous Lagrange scalars (degree 0: one value per cell)."""
    if NEW_API:
        return fem.functionspace(msh, ("DG", degree))
    return fem.FunctionSpace(msh, ("DG", degree))


def scalar_space(msh, degree: int = 1):
    if NEW_API:
        return fem.functionspace(msh, ("Lagrange", degree))
    return fem.FunctionSpace(msh, ("Lagrange", degree))


def vector_space(msh, degree: int = 1):
    if NEW_API:
        return fem.functionspace(msh, ("Lagrange", degree, (msh.geometry.dim,)))
    return fem.VectorFunctionSpace(msh, ("Lagrange", degree))


def locate_dofs_topological(spaces, dim: int, entities):
    """Boundary dofs; creates the facet→cell connectivity 0.9 needs first."""
    V = spaces[0] if isinstance(spaces, (tuple, list)) else spaces
    topo = V.mesh.topology
    topo.create_connectivity(dim, topo.dim)
    return fem.locate_dofs_topological(spaces, dim, entities)


# ---------------------------------------------------------------- forms and expressions
def _fc_key():
    return ("form_compiler_options", "jit_options") if NEW_API else \
        ("form_compiler_params", "jit_params")


def form(f, jit: dict | None = None, fc: dict | None = None):
    """Compile a UFL form (or list) with form-compiler and JIT options under either name."""
    kf, kj = _fc_key()
    return fem.form(f, **{kf: fc or {}, kj: jit or {}})


def interpolation_points(V) -> np.ndarray:
    ip = V.element.interpolation_points
    return ip() if callable(ip) else ip


def expression(e, V, jit: dict | None = None):
    """fem.Expression of ``e`` at the interpolation points of ``V`` (for ``interpolate``)."""
    kf, kj = _fc_key()
    X = interpolation_points(V)
    if NEW_API:
        return fem.Expression(e, X, comm=V.mesh.comm, **{kj: jit or {}})
    return fem.Expression(e, X, **{kj: jit or {}})


def constant(msh, value):
    """fem.Constant holding float(s) (an int value raises in 0.5.2)."""
    return fem.Constant(msh, np.asarray(value, dtype=ScalarType))


def constant_value(c) -> np.ndarray | float:
    """The value of a fem.Constant (``float(c)`` loops forever on 0.5.2)."""
    v = np.asarray(c.value)
    return float(v) if v.ndim == 0 else v.copy()


# ---------------------------------------------------------------- PETSc glue
def petsc_vec(u) -> PETSc.Vec:
    """The PETSc vector wrapping a Function's dofs."""
    return u.x.petsc_vec if NEW_API else u.vector


def apply_lifting(b, a, bcs, x0, scale: float):
    if NEW_API:
        return dolfinx.fem.petsc.apply_lifting(b, a, bcs=bcs, x0=x0, alpha=scale)
    return dolfinx.fem.petsc.apply_lifting(b, a, bcs=bcs, x0=x0, scale=scale)


def set_bc(b, bcs, x0, scale: float):
    if NEW_API:
        return dolfinx.fem.petsc.set_bc(b, bcs, x0=x0, alpha=scale)
    return dolfinx.fem.petsc.set_bc(b, bcs, x0=x0, scale=scale)


def create_matrix(a):
    return dolfinx.fem.petsc.create_matrix(a)


def create_vector(L):
    return dolfinx.fem.petsc.create_vector(L)


def assemble_matrix(A, a, bcs):
    return dolfinx.fem.petsc.assemble_matrix(A, a, bcs=bcs)


def assemble_vector(b, L):
    return dolfinx.fem.petsc.assemble_vector(b, L)


# ---------------------------------------------------------------- point location
def bb_tree(msh):
    if NEW_API:
        return geometry.bb_tree(msh, msh.topology.dim)
    return geometry.BoundingBoxTree(msh, msh.topology.dim)


def colliding_cells(msh, tree, points: np.ndarray):
    """AdjacencyList point → cells (owned and ghost) containing it; points (N, 3)."""
    if NEW_API:
        cand = geometry.compute_collisions_points(tree, points)
    else:
        cand = geometry.compute_collisions(tree, points)
    return geometry.compute_colliding_cells(msh, cand, points)


# ---------------------------------------------------------------- output
def write_meshtags(xdmf, tags, msh):
    if NEW_API:
        return xdmf.write_meshtags(tags, msh.geometry)
    return xdmf.write_meshtags(tags)
