"""Gmsh script: a rectangular layer of length L and depth H (nondimensional, H = 1 by default).

Structured (transfinite) mesh, ``nx`` cells along the slope and ``nz`` across the depth, made
of quadrilaterals (recombined; the default, see docs/numerics.md) or triangles. Physical groups:
the surface (cells) is 1; the facets are tagged

    BED = 1 (z = 0), OUTLET = 2 (x = L), SURFACE = 3 (z = H), INLET = 4 (x = 0).

``build(...)`` adds the model to gmsh's current model and meshes it (call it on one rank; the
solver distributes it with dolfinx's gmsh reader, see ``continuum.fem.layer``). Run as a script
to write a ``.msh`` file for inspection:

    python meshes/layer.py --nx 64 --nz 16 -o layer.msh
"""
from __future__ import annotations

import argparse

BED, OUTLET, SURFACE, INLET = 1, 2, 3, 4
CELLS = 1


def build(gmsh, length: float, depth: float, nx: int, nz: int, cell: str = "quadrilateral",
          name: str = "layer") -> None:
    """Add and mesh the layer [0, length] x [0, depth] in the current gmsh session."""
    gmsh.model.add(name)
    geo = gmsh.model.geo
    p = [geo.addPoint(0, 0, 0), geo.addPoint(length, 0, 0),
         geo.addPoint(length, depth, 0), geo.addPoint(0, depth, 0)]
    bed, outlet = geo.addLine(p[0], p[1]), geo.addLine(p[1], p[2])
    surface, inlet = geo.addLine(p[2], p[3]), geo.addLine(p[3], p[0])
    s = geo.addPlaneSurface([geo.addCurveLoop([bed, outlet, surface, inlet])])
    for c in (bed, surface):
        geo.mesh.setTransfiniteCurve(c, nx + 1)
    for c in (outlet, inlet):
        geo.mesh.setTransfiniteCurve(c, nz + 1)
    geo.mesh.setTransfiniteSurface(s, "Left")
    if cell == "quadrilateral":
        geo.mesh.setRecombine(2, s)
    elif cell != "triangle":
        raise ValueError(f"cell = {cell!r}: quadrilateral or triangle")
    geo.synchronize()
    gmsh.model.addPhysicalGroup(2, [s], CELLS)
    for tag, c in ((BED, bed), (OUTLET, outlet), (SURFACE, surface), (INLET, inlet)):
        gmsh.model.addPhysicalGroup(1, [c], tag)
    gmsh.model.mesh.generate(2)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--length", type=float, default=4.0)
    ap.add_argument("--depth", type=float, default=1.0)
    ap.add_argument("--nx", type=int, default=64)
    ap.add_argument("--nz", type=int, default=16)
    ap.add_argument("--cell", default="quadrilateral", choices=["quadrilateral", "triangle"])
    ap.add_argument("-o", "--output", default="layer.msh")
    a = ap.parse_args()
    import gmsh
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    build(gmsh, a.length, a.depth, a.nx, a.nz, a.cell)
    gmsh.write(a.output)
    gmsh.finalize()


if __name__ == "__main__":
    main()
