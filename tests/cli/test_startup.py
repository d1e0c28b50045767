"""``geoflap --help`` imports no numerical library (it imported cvxpy: 2.8 s); the option
lists spelled in the CLI agree with the modules they stand for. Times are measured in
``experiments/bench_cli.py``, not asserted here."""

from __future__ import annotations

import subprocess
import sys

from geoflap.cli import common, optimize, relax
from geoflap.model.registry import MODELS
from geoflap.optimize import scp
from geoflap.relax import field, program

HEAVY = ("numpy", "scipy", "cvxpy", "matplotlib", "sympy", "osqp", "geoflap.model._generated")


def test_help_imports_no_numerical_library():
    code = ("import sys; from geoflap.cli.main import main\n"
            "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            f"print(sorted(m for m in sys.modules if m.startswith({HEAVY!r})))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip().splitlines()[-1]
    assert out == "[]", out


def test_command_help_imports_no_numerical_library():
    for command in (["optimize", "--help"], ["relax", "--help"], ["plot", "stroke", "--help"]):
        code = ("import sys; from geoflap.cli.main import main\n"
                f"try:\n    main({command!r})\nexcept SystemExit:\n    pass\n"
                f"print(sorted(m for m in sys.modules if m.startswith({HEAVY!r})))")
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True).stdout.strip().splitlines()[-1]
        assert out == "[]", (command, out)


def test_spelled_choices_match_the_modules():
    assert set(common.MODEL_NAMES) == set(MODELS)
    assert optimize.OBJECTIVES == scp.OBJECTIVES and optimize.COSTS == scp.COSTS
    assert relax.METRICS == field.METRICS and relax.SOLVERS == program.SOLVERS
