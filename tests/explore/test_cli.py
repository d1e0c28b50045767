"""``geoflap explore``: bad settings stop the command with a message before a server starts."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

pytest.importorskip("panel", reason="the explorer needs the 'explore' extra (panel, bokeh)")

from geoflap.cli.main import main  # noqa: E402


@pytest.mark.parametrize("args, words", [
    (["--model", "nope"], "unknown model 'nope'"),
    (["--frame", "elsewhere"], "unknown frame 'elsewhere'"),
    (["--polygon", "circle"], "circle"),
    (["--stroke", "/nonexistent/stroke.csv"], "cannot read the stroke file"),
])
def test_bad_settings_fail_with_a_message(args, words):
    result = CliRunner().invoke(main, ["explore", *args])
    assert result.exit_code == 2
    assert words in result.output and "Traceback" not in result.output


def test_bad_stroke_file_fails_with_its_message(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("theta1,theta2\n1,x\n")
    result = CliRunner().invoke(main, ["explore", "--stroke", str(bad)])
    assert result.exit_code == 2 and "is not a number" in result.output
