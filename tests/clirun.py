"""Running the ``geoflap`` command in a given folder (the default outputs are relative)."""

import contextlib

from click.testing import CliRunner

from geoflap.cli.main import main


def run_in(args, cwd):
    """``geoflap ARGS`` with ``cwd`` as the current folder; the click result."""
    with contextlib.chdir(cwd):
        return CliRunner().invoke(main, args)
