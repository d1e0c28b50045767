"""The ``geoflap`` command line (click): one group, one module per command group.

Every command takes the physical parameters the same way: ``--a --b-over-a --c --rho-s
--rho-f`` (paper defaults 1, 0.1, 0, 1, 1). Heavy libraries are imported inside the commands,
so ``geoflap --help`` answers at once.
"""

from __future__ import annotations

import warnings

import click

from geoflap.cli import analysis, coordinates, explore, figures, model, optimize, relax, sweep


@click.group()
@click.version_option(package_name="geoflap")
def main() -> None:
    """Geometric mechanics of swimming in a perfect fluid (Ross 2006 and beyond).

    Exit codes: 0 done, 1 a result not to use (target missed, not converged, not finite),
    2 bad input. Default outputs go to results/<command>/<settings>/ (see docs/cli.md).
    """
    # every number a command prints is checked (geoflap.cli.common.check_finite); NumPy's
    # floating-point warnings on the way would only repeat the command's own message
    warnings.filterwarnings("ignore", category=RuntimeWarning)


main.add_command(model.derive)
main.add_command(model.curvature)
main.add_command(model.connection)
main.add_command(model.evaluate)
main.add_command(analysis.smallstroke)
main.add_command(analysis.frontier)
main.add_command(analysis.reproduce)
main.add_command(figures.plot)
main.add_command(figures.animate_command)
main.add_command(optimize.optimize)
main.add_command(relax.relax)
main.add_command(coordinates.coordinates)
main.add_command(sweep.sweep)
main.add_command(explore.explore)
