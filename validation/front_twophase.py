"""Two-phase (level-set) front over a dry rough bed: case 1 in the seed's regime (Fr = 2 by
default). The driver is `continuum.fem.twophase_run` (its docstring lists the options); a
case file with a [twophase] table runs the same through `continuum simulate`.

    python validation/front_twophase.py [--froude 2] [--t-end 100] [--slip-zone 0.125] ...
        [--theta DEG --mu0 --dmu --I0 --phi --d M --h-inf M] [--out results/front_twophase]
    python validation/front_twophase.py --resume DIR [--t-end T]
    python validation/front_twophase.py --compare DIR_A DIR_B [--last] [--align]
    python validation/front_twophase.py --compare DIR_A DIR_B --mean T_A T_B   (two time-mean fronts)
    python validation/front_twophase.py --average DIR T_MIN
    python validation/front_twophase.py --settling DIR   (snapshot-to-snapshot max |ΔH|, body and head)
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from continuum.fem.twophase_run import cli  # noqa: E402

if __name__ == "__main__":
    sys.exit(cli())
