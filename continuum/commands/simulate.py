"""Run a travelling-front case in the frame of the front.

CASE is a TOML file with a [front] table of `continuum.front_case.FrontCase` fields; the
physics flags override it. Without a [twophase] table it is the moving-layer μ(I) front over a
precursor film (`continuum.fem.front.run_front`): front_profile.csv, history.csv, summary.json,
fields and figures under --out, a checkpoint every 50 steps (`--resume DIR` continues from it),
`steady` says whether the steady-state criteria were met.

With a [twophase] table it is the two-phase (level-set) front over a dry bed
(`continuum.fem.twophase_run`): the table's keys are that driver's options (`slip_zone = 0.0625`
is `--slip-zone 0.0625`; `volume_correction = false` is `--no-volume-correction`), [front] gives
the physics (theta_deg, mu0, delta_mu, I0, phi, d, and froude or h_inf; its other fields do not
apply and are refused). Status: experimental, see docs/front.md.
"""
from __future__ import annotations

NAME = "simulate"
HELP = "run a travelling-front case file (experimental)"


def add_arguments(p):
    p.add_argument("case", metavar="CASE.toml", help="case file with a [front] table")
    p.add_argument("--out", required=True, help="result directory")
    from continuum.front_case import add_physics_arguments
    add_physics_arguments(p)
    p.add_argument("--resume", metavar="DIR", help="continue the interrupted run whose checkpoint is in DIR "
                   "(same case file, flags and number of ranks)")


def run(args):
    from pathlib import Path

    from continuum.errors import ParameterError
    from continuum.front_case import load_case

    from continuum.front_case import read_case_file
    table = read_case_file(args.case)
    if "twophase" in table:
        return _run_twophase(args, table)
    case = load_case(args.case, theta_deg=args.theta, mu0=args.mu0, delta_mu=args.dmu, I0=args.I0,
                     phi=args.phi, d=args.d, h_inf=args.h_inf)
    from mpi4py import MPI

    from continuum.fem.front import run_front  # after validation: no compilation for bad input

    if args.resume and not (Path(args.resume) / "checkpoint.json").exists():
        raise ParameterError("resume", args.resume, "a directory with checkpoint.json", "no checkpoint there")
    s = run_front(case, args.out, MPI.COMM_WORLD, resume=args.resume)
    if MPI.COMM_WORLD.rank == 0:
        print(f"steady = {s['steady']}, |u.n|/c = {s['kinematic_residual']:.2e}, dofs = {s['dofs']}, "
              f"wall = {s['wall_time_s']:.0f} s -> {args.out}")
    return 0 if s["steady"] else 1


# [front] field -> the two-phase driver's flag
_TWOPHASE_PHYSICS = {"theta_deg": "theta", "mu0": "mu0", "delta_mu": "dmu", "I0": "I0", "phi": "phi",
                     "d": "d", "h_inf": "h_inf", "froude": "froude"}


# the driver's flags that are not a run's options (another mode, or the command's own)
_NOT_OPTIONS = ("out", "resume", "reuse", "compare", "average", "settling", "crossing")


def _run_twophase(args, table: dict) -> int:
    from continuum.fem.twophase_run import cli
    return cli(twophase_argv(args, table))


def twophase_argv(args, table: dict) -> list:
    """The case file's [front] physics and [twophase] options as the driver's command line; the
    flags given here override the file. Unknown keys are refused in one line before any
    compilation (the driver's own checks then apply, e.g. FrontCase's ranges)."""
    from continuum.errors import ParameterError
    from continuum.fem.twophase_run import build_parser
    from continuum.front_case import PHYSICS_FLAGS

    front, opts = table.get("front", {}), table["twophase"]
    known = {a.dest: a for a in build_parser()._actions}
    argv = []
    for k, v in front.items():
        if k not in _TWOPHASE_PHYSICS:
            raise ParameterError(f"[front] {k}", v, ", ".join(sorted(_TWOPHASE_PHYSICS)),
                                 "a two-phase case takes the physics only")
        argv += [f"--{_TWOPHASE_PHYSICS[k].replace('_', '-')}", str(v)]
    for k, v in opts.items():
        if k in _NOT_OPTIONS or k not in known or k in _TWOPHASE_PHYSICS.values():
            valid = sorted(d for d in known if d not in ("help", *_NOT_OPTIONS, *_TWOPHASE_PHYSICS.values()))
            raise ParameterError(f"[twophase] {k}", v, ", ".join(valid))
        act = known[k]
        if (act.nargs == 0) != isinstance(v, bool):    # a flag takes true/false, a value not
            raise ParameterError(f"[twophase] {k}", v, "true or false" if act.nargs == 0
                                 else f"a value of type {act.type.__name__ if act.type else 'str'}")
        if isinstance(v, bool):
            if v != act.default:    # store_true / store_false flags
                argv.append(act.option_strings[0])
            continue
        if isinstance(v, list):        # refine_window = [3.5, 6.5] is --refine-window 3.5 6.5
            if not isinstance(act.nargs, int) or len(v) != act.nargs:
                raise ParameterError(f"[twophase] {k}", v, f"a list of {act.nargs} values"
                                     if isinstance(act.nargs, int) else "a single value")
            argv += [act.option_strings[0], *(str(x) for x in v)]
            continue
        argv += [act.option_strings[0], str(v)]
    for flag in PHYSICS_FLAGS:
        val = getattr(args, flag)
        if val is not None:
            argv += [f"--{flag.replace('_', '-')}", str(val)]
    argv += ["--resume", args.resume] if args.resume else ["--out", args.out]
    return argv
