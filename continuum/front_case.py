"""The travelling-front case: one frozen, validated parameter set (SI at the interface).

Validated once, before any compilation: the slope must allow a steady flow, the film must be
thinner than the flow and resolved by the mesh, the upstream domain must be long enough for
the relaxation length of the depth-averaged theory. ``from_mapping`` builds it from a TOML
table and rejects unknown keys; CLI flags override single entries.

Scales (nondimensional inside): length h∞, velocity sqrt(g h∞), time h∞/sqrt(g h∞),
pressure ρ_b g h∞ with ρ_b = φ ρ_s.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass, fields, replace

import numpy as np

from continuum.cases import SlopeAndLaw
from continuum.errors import ParameterError, require_in, require_positive
from continuum.physics import bagnold, travelling
from continuum.physics.front import FrontTheory
from continuum.physics.rheology import LAWS, make_rheology


#: where the precursor film's bed is at rest: in the lab ("lab") or in the front's frame ("front")
FILM_BEDS = ("lab", "front")


@dataclass(frozen=True)
class FrontCase(SlopeAndLaw):
    """A steady flow of depth h_inf ending in a front, over a precursor film of depth h_film."""

    theta_deg: float = 27.0
    rheology: str = "fractional"
    mu0: float = 0.41
    delta_mu: float = 0.35
    I0: float = 0.38
    phi: float = 0.6
    d: float = 0.2e-3            # m
    h_inf: float = 0.0           # m; 0: from `froude`
    froude: float = 2.0          # used when h_inf = 0
    h_film_over_d: float = 2.0   # precursor film depth in grain diameters
    film_bed: str = "lab"        # "lab": film on the no-slip bed (enters at -c); "front": the bed
                                 # under the film moves with the front (slip at the contact line)
    length_up: float = 0.0       # upstream length / h_inf behind H = 1/2; 0: 1.2 x relaxation
    length_down: float = 0.0     # downstream length / h_inf ahead of H = 1/2; 0: tail to h_f/10, + 4
    dx_front: float = 0.25       # cell length / h_inf in the front region
    dx_max: float = 2.0          # largest cell length / h_inf (far upstream)
    nz: int = 8                  # cells across the depth (in every column: the film too)
    eps_gamma: float = 1e-5      # regularisation of |γ̇| (units sqrt(g/h_inf))
    delta_p: float = 1e-4        # regularisation of p (units ρ_b g h_inf)
    quadrature_degree: int = 4
    pressure: str = "continuous"  # or "discontinuous": Q2-P1disc, mass-conservative per cell
    t_end: float = 200.0         # h_inf / sqrt(g h_inf)
    dt: float = 0.05
    dt_max: float = 2.0
    fssa: float = 1.0            # free-surface stabilisation weight (Kaus et al. 2010)
    steady_tol: float = 1e-3     # max |u.n| / c at the surface
    flux_tol: float = 1e-3       # column-flux uniformity, units c h_inf
    steady_criterion: str = "kinematic"  # or "stationary": max |dh/dt|/c in place of |u.n|/c
    initial_alpha: float = 1.25  # initial shape: the depth-averaged front with this α
    rho_s: float = 2500.0
    g: float = bagnold.G

    def __post_init__(self):
        if self.rheology not in LAWS:
            raise ParameterError("rheology", self.rheology, "one of " + ", ".join(LAWS))
        rheo = make_rheology(self.rheology, self.mu0, self.delta_mu, self.I0)
        require_in("theta", self.theta_deg, 0.0, 90.0, unit="°")
        rheo.check_theta(math.radians(self.theta_deg))
        bagnold.check_phi(self.phi)
        require_positive("d", self.d)
        if self.h_inf == 0.0:
            require_positive("froude", self.froude)
        else:
            require_positive("h_inf", self.h_inf)
        film = self.film_theory(max(1.25, self.initial_alpha))
        X, Hh = film.profile() if film is not None else (None, None)
        if self.length_up == 0.0:
            if film is not None:
                # over a subcritical film: the film wave's relaxation to 1e-3 of h∞ (measured:
                # stopping at 1% left h = 0.995 at the inlet, and the flux mismatch made the
                # front drift at 4e-3 c)
                L = -float(np.interp(-(1.0 - 1e-3), -Hh, X))
            else:
                L = travelling.relaxation_length(self._theory0(), 1e-2)
            object.__setattr__(self, "length_up", round(1.2 * L, 1))
        if self.length_down == 0.0:
            if film is not None:
                hf = self.h_film / self.h
                L = float(np.interp(hf * (1.0 + 1e-3), Hh[::-1], X[::-1])) + 2.0
            else:
                th = self._theory0()
                # the inertial tail is long (e-folding ≈ 4 h∞ at Fr = 2): end where it has fallen
                # to a tenth of the film, so that the outlet sees the film and not the front
                H_tail = min(0.1 * self.h_film / self.h, 0.3)
                L = float(th.X(0.5) - th.X(H_tail)) / -th.slope_excess + 4.0
            object.__setattr__(self, "length_down", round(L, 1))
        for name in ("length_up", "length_down", "dx_front", "dx_max", "t_end", "dt", "dt_max",
                     "steady_tol", "flux_tol", "rho_s", "g", "h_film_over_d"):
            require_positive(name, getattr(self, name))
        if self.pressure not in ("continuous", "discontinuous"):
            raise ParameterError("pressure", self.pressure, "continuous or discontinuous")
        if self.steady_criterion not in ("kinematic", "stationary"):
            raise ParameterError("steady_criterion", self.steady_criterion, "kinematic or stationary")
        if self.film_bed not in FILM_BEDS:
            raise ParameterError("film_bed", self.film_bed, " or ".join(FILM_BEDS))
        if self.initial_alpha < 1.0:
            raise ParameterError("initial_alpha", self.initial_alpha, "[1, inf)")
        if not (0.0 <= self.fssa <= 2.0):
            raise ParameterError("fssa", self.fssa, "[0, 2]")
        for name in ("eps_gamma", "delta_p"):
            v = float(getattr(self, name))
            if not (v >= 0.0 and math.isfinite(v)):
                raise ParameterError(name, v, "[0, inf)")
        for name, lo in (("nz", 2), ("quadrature_degree", 1)):
            v = getattr(self, name)
            if not isinstance(v, int) or v < lo:
                raise ParameterError(name, v, f"integers >= {lo}")
        hf = self.h_film
        if not hf < 0.5 * self.h:
            raise ParameterError("h_film_over_d", self.h_film_over_d,
                                 f"(0, {0.5 * self.h / self.d:.4g})", "the film must be thinner than half the flow")
        if self.dx_front > self.dx_max:
            raise ParameterError("dx_front", self.dx_front, f"(0, dx_max = {self.dx_max:g}]")
        # the front must be resolved: several cells over its length X(0.2) - X(0.8)
        L = self.theory().front_length() / self.theory().slope_excess
        if self.dx_front > L / 4:
            raise ParameterError("dx_front", self.dx_front, f"(0, {L / 4:.3g}] h_inf",
                                 f"at least 4 cells over the front length {L:.3g} h_inf")
        # over a subcritical film the toe, where the front joins the film, must be resolved:
        # at least 2 cells from 10% to 1% of the step above the film (measured at Fr 0.3, film
        # 2 d, nz 4: with 1.9 cells there H is off by 0.018 next to the film against dx/4,
        # with 3.8 cells by 0.006-0.010; docs/front.md, "The film's toe and dx")
        if film is not None:
            hf = self.h_film / self.h
            o = np.argsort(Hh)
            toe = float(np.interp(hf + 0.01 * (1.0 - hf), Hh[o], X[o])
                        - np.interp(hf + 0.1 * (1.0 - hf), Hh[o], X[o]))
            if self.dx_front > toe / 2:
                raise ParameterError("dx_front", self.dx_front, f"(0, {toe / 2:.3g}] h_inf",
                                     f"at least 2 cells over the film's toe ({toe:.3g} h_inf from "
                                     f"10% to 1% of the step above the film)")
        # the upstream domain must hold the relaxation to within 1% of h_inf
        relax = travelling.relaxation_length(self.theory(), 1e-2)
        if self.length_up < relax:
            raise ParameterError("length_up", self.length_up, f"[{relax:.3g}, inf) h_inf",
                                 "shorter than the relaxation length to 1% of the depth-averaged front")

    # ------------------------------------------------------------ derived
    @property
    def h(self) -> float:
        """Upstream depth h∞ (m)."""
        if self.h_inf:
            return self.h_inf
        return bagnold.h_inf_for_froude(self.froude, self.theta, self.d, self.rheo, self.phi)

    @property
    def h_film(self) -> float:
        return self.h_film_over_d * self.d

    @property
    def froude_number(self) -> float:
        return bagnold.froude(self.h, self.theta, self.d, self.rheo, self.phi)

    @property
    def u_mean(self) -> float:
        return bagnold.mean_velocity(self.h, self.theta, self.d, self.rheo, self.phi, self.g)

    @property
    def c(self) -> float:
        """Front speed (m/s) from the flux balance with the film."""
        speed = (travelling.front_speed_with_film if self.film_bed == "lab"
                 else travelling.front_speed_comoving_film)
        return speed(self.h, self.h_film, self.theta, self.d, self.rheo,
                                                self.phi, self.g)

    @property
    def scales(self) -> dict:
        U = math.sqrt(self.g * self.h)
        P = self.phi * self.rho_s * self.g * self.h
        return {"length": self.h, "velocity": U, "time": self.h / U, "pressure": P,
                "strain_rate": U / self.h, "viscosity": P * self.h / U}

    def _theory0(self) -> FrontTheory:
        """The depth-averaged front used to size the domain: α = 5/4 (Bagnold), whose
        relaxation and tail are longer than the plug-flow front's."""
        return FrontTheory(self.rheo, self.theta, max(1.25, self.initial_alpha),
                           bagnold.froude(self.h, self.theta, self.d, self.rheo, self.phi))

    def film_theory(self, alpha: float | None = None):
        """The depth-averaged wave over this film (`travelling.FilmFront`), or None when the
        film's bed moves with the front or the film is supercritical (no smooth wave)."""
        if self.film_bed != "lab" or not self.h_film < 0.5 * self.h:
            return None
        a = self.initial_alpha if alpha is None else alpha
        try:
            return travelling.FilmFront(self.rheo, self.theta, self.froude_number, self.h_film / self.h,
                                        self.d / self.h, a, self.phi)
        except ParameterError:
            return None

    def initial_height(self, xi):
        """Initial h(ξ)/h∞ with H = 1/2 at ξ = 0: the film wave if there is one, else the seed's
        front (α = initial_alpha) raised onto the film, h = h_f + (1 - h_f) H."""
        hf = self.h_film / self.h
        film = self.film_theory()
        if film is not None:
            h = film.h_of_xi(xi)
        else:
            th = self.theory()
            H = th.H_of_X(xi * th.slope_excess + float(th.X(0.5)))
            h = hf + (1.0 - hf) * H
        h[0], h[-1] = 1.0, hf
        return h

    def theory(self, alpha: float | None = None) -> FrontTheory:
        a = self.initial_alpha if alpha is None else alpha
        return FrontTheory(self.rheo, self.theta, a, self.froude_number)

    def to_dict(self) -> dict:
        d = asdict(self)
        d.update(h_inf_m=self.h, h_film_m=self.h_film, froude_number=self.froude_number,
                 c_m_per_s=self.c, u_mean_m_per_s=self.u_mean)
        return d

    @classmethod
    def from_mapping(cls, m: dict, **overrides) -> "FrontCase":
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(m) - names)
        if unknown:
            raise ParameterError("case key", unknown[0], "one of " + ", ".join(sorted(names)))
        return cls(**{**m, **{k: v for k, v in overrides.items() if v is not None}})

    def with_(self, **kw) -> "FrontCase":
        return replace(self, **kw)


# the command-line flags that override a case's physics -> FrontCase fields
PHYSICS_FLAGS = {"theta": "theta_deg", "mu0": "mu0", "dmu": "delta_mu", "I0": "I0", "phi": "phi",
                 "d": "d", "h_inf": "h_inf"}


def add_physics_arguments(p, h_inf_help: str = "upstream depth (m)"):
    """The physics flags (``--theta`` degrees, ``--mu0``, ``--dmu``, ``--I0``, ``--phi``, ``--d``
    and ``--h-inf`` metres), default None: the case's value."""
    p.add_argument("--theta", type=float, help="slope (degrees)")
    p.add_argument("--mu0", type=float)
    p.add_argument("--dmu", type=float, help="delta_mu")
    p.add_argument("--I0", type=float)
    p.add_argument("--phi", type=float)
    p.add_argument("--d", type=float, help="grain diameter (m)")
    p.add_argument("--h-inf", type=float, help=h_inf_help)


def read_case_file(path: str) -> dict:
    """The tables of a TOML case file; a missing or malformed file is an `InputFileError`."""
    import tomllib

    from continuum.errors import InputFileError

    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise InputFileError(f"{path}: no such file") from None
    except tomllib.TOMLDecodeError as e:
        raise InputFileError(f"{path}: not valid TOML ({e})") from None


def load_case(path: str, **overrides) -> FrontCase:
    """Read a TOML case file (table [front] or top level)."""
    data = read_case_file(path)
    data = data.get("front", data)
    with warnings.catch_warnings():
        return FrontCase.from_mapping(data, **overrides)
