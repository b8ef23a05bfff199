"""Case objects: one frozen, validated parameter set per run, in SI units.

A case is validated once, when it is made, before anything is compiled: a bad value raises
`ParameterError` (the CLI prints one line and exits 2). ``from_mapping`` builds a case from a
dict (a TOML table, say) and rejects unknown keys. The FEM code reads the nondimensional
numbers it needs from `BagnoldCase.scales` and the derived properties; nothing else converts
units.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

from continuum.errors import ParameterError, require_in, require_positive
from continuum.physics import bagnold
from continuum.physics.rheology import LAWS, make_rheology

CELLS = ("quadrilateral", "triangle")


class SlopeAndLaw:
    """θ in radians and the validated `Rheology` of a case with fields theta_deg, rheology,
    mu0, delta_mu, I0 (shared by the Bagnold and the front cases)."""

    @property
    def theta(self) -> float:
        """Slope in radians."""
        return math.radians(self.theta_deg)

    @property
    def rheo(self):
        return make_rheology(self.rheology, self.mu0, self.delta_mu, self.I0)


@dataclass(frozen=True)
class BagnoldCase(SlopeAndLaw):
    """Steady or transient uniform flow of a layer of depth ``h`` down a slope ``theta_deg``.

    Defaults are case 1 of issue 3: θ = 27°, fractional law (μ0, Δμ, I0) = (0.41, 0.35, 0.38),
    φ = 0.6, h/d = 25. Numerical parameters: ``nz`` cells across the depth, ``nx`` along the
    slope (default ``length_over_h * nz``), ``cell`` the cell type, ``eps_gamma`` and
    ``delta_p`` the (nondimensional) regularisation of |γ̇| and of p (see
    `continuum.fem.flow`), ``quadrature_degree`` the degree of the nonlinear forms.
    """

    theta_deg: float = 27.0
    rheology: str = "fractional"
    mu0: float = 0.41
    delta_mu: float = 0.35
    I0: float = 0.38
    phi: float = 0.6
    d: float = 0.5e-3          # m, grain diameter
    h: float = 12.5e-3         # m, layer depth
    rho_s: float = 2500.0      # kg/m^3, grain density (only scales the SI pressure)
    g: float = bagnold.G       # m/s^2
    nz: int = 16
    nx: int = 0                # 0: length_over_h * nz (square cells)
    length_over_h: float = 4.0
    cell: str = "quadrilateral"
    eps_gamma: float = 1e-6    # regularisation of |γ̇|, units sqrt(g/h)
    delta_p: float = 1e-6      # regularisation of p, units ρ_b g h
    quadrature_degree: int = 4

    def __post_init__(self):
        if self.rheology not in LAWS:
            raise ParameterError("rheology", self.rheology, "one of " + ", ".join(LAWS))
        rheo = make_rheology(self.rheology, self.mu0, self.delta_mu, self.I0)
        theta = require_in("theta", self.theta_deg, 0.0, 90.0, unit="°")
        rheo.check_theta(math.radians(theta))
        bagnold.check_phi(self.phi)
        for name in ("d", "h", "rho_s", "g", "length_over_h"):
            require_positive(name, getattr(self, name))
        for name in ("eps_gamma", "delta_p"):
            v = float(getattr(self, name))
            if not (v >= 0.0 and math.isfinite(v)):
                raise ParameterError(name, v, "[0, inf)")
        if self.h / self.d < 1.0:
            raise ParameterError("h/d", self.h / self.d, "[1, inf)", "layer thinner than a grain")
        _require_int("nz", self.nz, 1)
        _require_int("nx", self.nx, 0)
        _require_int("quadrature_degree", self.quadrature_degree, 1)
        if self.cell not in CELLS:
            raise ParameterError("cell", self.cell, " or ".join(CELLS))

    # ------------------------------------------------------------ derived quantities
    @property
    def n_x(self) -> int:
        return self.nx if self.nx > 0 else max(1, int(round(self.length_over_h * self.nz)))

    @property
    def I_theta(self) -> float:
        return bagnold.inertial_number_theta(self.rheo, self.theta)

    @property
    def rho_b(self) -> float:
        return self.phi * self.rho_s

    @property
    def scales(self) -> dict:
        """Nondimensionalisation: length h, velocity sqrt(g h), time sqrt(h/g), stress ρ_b g h."""
        U = math.sqrt(self.g * self.h)
        return {"length": self.h, "velocity": U, "time": self.h / U,
                "pressure": self.rho_b * self.g * self.h, "strain_rate": U / self.h,
                "viscosity": self.rho_b * self.g * self.h * self.h / U}

    def exact_velocity(self, z):
        """Exact Bagnold u(z) in m/s (z in m)."""
        return bagnold.velocity_profile(z, self.h, self.theta, self.d, self.rheo, self.phi, self.g)

    def exact_pressure(self, z):
        """Lithostatic pressure ρ_b g cos θ (h - z) in Pa."""
        return self.rho_b * self.g * math.cos(self.theta) * (self.h - z)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_mapping(cls, mapping: dict) -> "BagnoldCase":
        """Case from a dict; an unknown key raises ParameterError."""
        known = {f.name for f in fields(cls)}
        for k in mapping:
            if k not in known:
                raise ParameterError("parameter", k, "one of " + ", ".join(sorted(known)),
                                     "unknown parameter")
        return cls(**mapping)


def _require_int(name, value, lo):
    if isinstance(value, bool) or not isinstance(value, int) or value < lo:
        raise ParameterError(name, value, f"integer >= {lo}")
