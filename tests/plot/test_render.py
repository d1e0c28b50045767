"""The figures as a referee sees them: every PDF page rendered to PNG (poppler's
``pdftoppm``, installed by ``.ci/run``) is a real picture; one phase and one orientation for
every route to the figures; one ``D`` on every figure of a stroke; the frontier never draws
an unconverged point as a frontier point."""

from __future__ import annotations

import shutil
import subprocess

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.image import imread  # noqa: E402

from geoflap.dynamics.displacement import net_displacement  # noqa: E402
from geoflap.model.params import PAPER  # noqa: E402
from geoflap.plot import figures  # noqa: E402
from geoflap.plot.shape_space import save_figure  # noqa: E402
from geoflap.stroke.stroke import Stroke  # noqa: E402

# a loop with some character: the middle joint overshoots and dips
LOOP = Stroke(Stroke.ellipse([0.9, 1.2], [0.8, 0.9], 0.6, n=64).samples
              + 0.05 * np.sin(4 * np.pi * np.arange(64) / 64)[:, None])

needs_pdftoppm = pytest.mark.skipif(shutil.which("pdftoppm") is None,
                                    reason="poppler-utils (pdftoppm) not installed")


def _rendered(pdf, tmp_path) -> np.ndarray:
    folder = tmp_path / "rendered"
    folder.mkdir(exist_ok=True)
    subprocess.run(["pdftoppm", "-png", "-r", "40", "-f", "1", "-l", "1", str(pdf),
                    str(folder / pdf.stem)], check=True, capture_output=True)
    (png,) = sorted(folder.glob(f"{pdf.stem}*.png"))
    return imread(png)[..., :3]


@needs_pdftoppm
@pytest.mark.parametrize("name", ["plot_stroke", "plot_snapshots", "plot_tips",
                                  "plot_displacement"])
def test_pdf_pages_are_not_blank(name, tmp_path):
    ax = getattr(figures, name)("flapper4", LOOP, PAPER)
    paths = save_figure(ax.figure, tmp_path / f"{name}.png", pdf=True)
    plt.close(ax.figure)
    img = _rendered(paths[1], tmp_path)
    ink = np.mean(img < 0.9)  # share of pixels that are not (nearly) white
    assert img.shape[0] > 100 and img.shape[1] > 100
    assert 0.02 < ink < 0.98, (name, ink)
    assert len(np.unique((img * 255).astype(np.uint8).reshape(-1, 3), axis=0)) > 20
    png = imread(paths[0])[..., :3]  # the PNG shows the same picture (same aspect)
    assert abs(png.shape[0] / png.shape[1] - img.shape[0] / img.shape[1]) < 0.02


def test_the_phase_does_not_depend_on_where_the_samples_start():
    chosen = figures.canonical_phase("flapper4", LOOP, PAPER)
    for k in (1, 17, 40):
        again = figures.canonical_phase("flapper4", LOOP.shifted(k), PAPER)
        assert np.array_equal(again.samples, chosen.samples), k
    # only rotated: same loop, same numbers
    assert any(np.array_equal(chosen.samples, LOOP.shifted(k).samples) for k in range(64))


def test_the_balanced_phase_shows_both_overshoot_and_dip():
    chosen = figures.canonical_phase("flapper4", LOOP, PAPER)
    _, y = figures.displacement_curve("flapper4", chosen, PAPER)
    D = y[-1]
    over, dip = y.max() - D, -y.min()
    assert over > 0 and dip > 0
    # no other start makes the smaller of the two larger
    for k in range(0, 64, 4):
        _, yk = figures.displacement_curve("flapper4", LOOP.shifted(k), PAPER)
        assert min(yk.max() - D, -yk.min()) <= min(over, dip) + 1e-9


def test_forward_orientation():
    back = LOOP.reversed()
    assert float(net_displacement("flapper4", back.samples, PAPER)) < 0
    fwd = figures.forward_oriented("flapper4", back, PAPER)
    assert float(net_displacement("flapper4", fwd.samples, PAPER)) > 0
    assert figures.forward_oriented("flapper4", LOOP, PAPER) is LOOP


def test_every_figure_states_the_same_d():
    D = float(net_displacement("flapper4", LOOP.samples, PAPER))
    texts = []
    for name in ("plot_stroke", "plot_snapshots", "plot_displacement"):
        ax = getattr(figures, name)("flapper4", LOOP, PAPER)
        texts.append(" ".join([ax.get_title()] + [t.get_text() for t in ax.texts]
                              + [t.get_text() for t in ax.get_legend().get_texts()]))
        plt.close(ax.figure)
    shown = f"{D:.3g}"
    assert all(shown in t for t in texts), (shown, texts)


def test_the_frontier_draws_unconverged_points_apart():
    class _Front:  # the fields plot_frontier reads
        d = np.array([0.1, 0.2, 0.4, 0.8])
        W = np.array([250.0, 520.0, 1200.0, 9e8])
        status = ("CONVERGED", "CONVERGED", "CONVERGED", "ITERATION_LIMIT")

    ax = figures.plot_frontier(_Front, 2401.0)
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    frontier = next(v for k, v in lines.items() if k.startswith("frontier"))
    assert np.array_equal(frontier.get_xdata(), [0.1, 0.2, 0.4])
    assert any("not converged" in k for k in lines)
    assert ax.get_ylim()[1] < 1e5  # the 9e8 point does not set the scale
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("p = 4" in t for t in labels) and "p$ = power" in ax.get_title()
    plt.close(ax.figure)
