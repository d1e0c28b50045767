"""Bad output paths: every command that writes, with every kind of bad path, stops with one
``Error:`` line naming the path (exit 2), never a traceback, and writes nothing.

Before the one validator (``geoflap.cli.common.output_path``) several of these raised
tracebacks (``curvature --out x.txt``, ``curvature --out afile/c.png``, ``reproduce --out
afile``, an uncreatable folder).
"""

from __future__ import annotations

import os

import pytest
from clirun import run_in

from geoflap.cli.common import EXIT_USAGE, CommandError, output_path

ELLIPSE = ["--ellipse", "0.4,0.3,0.6,0.4", "--samples", "64"]

#: (command words, does it write a file (suffixes) or a folder)
FILE_COMMANDS = {
    "curvature": (["curvature", "--grid", "11"], ".png"),
    "smallstroke": (["smallstroke", "--grid", "11"], ".png"),
    "plot stroke": (["plot", "stroke", *ELLIPSE], ".png"),
    "plot snapshots": (["plot", "snapshots", *ELLIPSE], ".png"),
    "plot tips": (["plot", "tips", *ELLIPSE], ".png"),
    "plot displacement": (["plot", "displacement", *ELLIPSE], ".png"),
    "animate": (["animate", *ELLIPSE], ".gif"),
}
FOLDER_COMMANDS = {
    "optimize": ["optimize", "--starts", "1", "--nodes", "16", "--max-iter", "1",
                 "--workers", "1", "--no-progress"],
    "frontier": ["frontier", "--points", "2", "--nodes", "16", "--max-iter", "1"],
    "relax": ["relax", "--grid", "7", "--refine", "0", "--mus", "1", "--no-bound", "--quiet"],
    "reproduce": ["reproduce", "--quick", "--quiet", "--workers", "1"],
}




def _bad_paths(tmp_path, suffix: str | None):
    """name -> (path, what the message must contain)."""
    afile = tmp_path / "afile"
    afile.write_text("not a folder")
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    cases = {
        "under a file": (str(afile / f"x{suffix or ''}"), "is a file"),
        "uncreatable": ("/proc/geoflap-no/such" + (suffix or ""), "cannot create"),
    }
    if os.geteuid() != 0:  # root writes anywhere
        cases["unwritable"] = (str(locked / f"sub/x{suffix or ''}"), "")
    if suffix is None:
        cases["equal to a file"] = (str(afile), "is a file")
    else:
        cases["wrong format"] = (str(tmp_path / "x.txt"), "unsupported format")
        cases["no suffix"] = (str(tmp_path / "x"), "no file suffix")
        cases["a folder"] = (str(tmp_path), "is a folder")
    return cases


@pytest.mark.parametrize("command", sorted(FILE_COMMANDS))
def test_file_commands_refuse_every_bad_path(command, tmp_path):
    args, suffix = FILE_COMMANDS[command]
    for kind, (path, words) in _bad_paths(tmp_path, suffix).items():
        before = sorted(p.name for p in tmp_path.rglob("*"))
        r = run_in([*args, "--out", path], tmp_path)
        assert r.exit_code == EXIT_USAGE, (command, kind, r.output)
        assert isinstance(r.exception, SystemExit), (command, kind, r.exception)
        assert r.output.startswith("Error: --out"), (command, kind, r.output)
        assert words in r.output, (command, kind, r.output)
        assert "Traceback" not in r.output
        assert sorted(p.name for p in tmp_path.rglob("*")) == before, (command, kind)


@pytest.mark.parametrize("command", sorted(FOLDER_COMMANDS))
def test_folder_commands_refuse_every_bad_path(command, tmp_path):
    for kind, (path, words) in _bad_paths(tmp_path, None).items():
        r = run_in([*FOLDER_COMMANDS[command], "--out", path], tmp_path)
        assert r.exit_code == EXIT_USAGE, (command, kind, r.output)
        assert isinstance(r.exception, SystemExit), (command, kind, r.exception)
        assert r.output.startswith("Error: --out"), (command, kind, r.output)
        assert words in r.output, (command, kind, r.output)
        assert not (tmp_path / "results").exists()


def test_derive_latex_path_is_checked(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("x")
    r = run_in(["derive", "--latex", str(afile / "m.tex")], tmp_path)
    assert r.exit_code == EXIT_USAGE and "Error: --latex" in r.output and "is a file" in r.output
    r = run_in(["derive", "--latex", str(tmp_path / "m.pdf")], tmp_path)
    assert r.exit_code == EXIT_USAGE and "unsupported format '.pdf'" in r.output


def test_validator_accepts_good_paths_and_leaves_nothing_behind(tmp_path):
    p = output_path(tmp_path / "a" / "b" / "fig.PNG", suffixes=(".png",))
    assert p.name == "fig.PNG" and not (tmp_path / "a").exists()  # probed, then removed
    q = output_path(tmp_path / "c" / "d", folder=True, create=True)
    assert q.is_dir()
    with pytest.raises(CommandError) as err:
        output_path(q, suffixes=(".png",))
    assert err.value.exit_code == EXIT_USAGE and str(q) in err.value.message


def test_bad_stroke_files_name_the_file(tmp_path):
    """The input side: a header-only CSV, a binary file, a folder, a missing file."""
    header = tmp_path / "header.csv"
    header.write_text("theta1,theta2\n")
    binary = tmp_path / "binary.csv"
    binary.write_bytes(bytes(range(256)))
    for path, words in ((header, "no samples"), (binary, "not a text file"),
                        (tmp_path, "is a folder"), (tmp_path / "missing.csv", "cannot read")):
        r = run_in(["evaluate", "--stroke", str(path)], tmp_path)
        assert r.exit_code == EXIT_USAGE, r.output
        assert str(path) in r.output and words in r.output, r.output
        assert "zero-size" not in r.output and "codec" not in r.output
