"""The paper's figures (geoflap.plot.figures) and their commands (geoflap plot ..., geoflap
animate):
non-trivial images, data inside the axes, and the drawn geometry equal to the physics."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from click.testing import CliRunner  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.image import imread  # noqa: E402
from matplotlib.patches import Ellipse  # noqa: E402
from PIL import Image  # noqa: E402

from geoflap.cli.main import main  # noqa: E402
from geoflap.dynamics.displacement import holonomy, net_displacement  # noqa: E402
from geoflap.geometry import se2  # noqa: E402
from geoflap.model.params import PAPER, LinkParams  # noqa: E402
from geoflap.model.registry import get_model  # noqa: E402
from geoflap.plot import figures
from geoflap.plot.shape_space import save_figure  # noqa: E402
from geoflap.stroke.stroke import Stroke  # noqa: E402

FLAPPER = Stroke.ellipse([0.4, 0.3], [0.6, 0.4])
CHAIN = Stroke.ellipse([0.2, -0.1], [0.8, 0.6], tilt=0.3, n=120)  # N not a multiple of 8
CASES = [("flapper4", FLAPPER), ("chain3", CHAIN)]
ODD = LinkParams(a=1.3, b_over_a=0.2, c=0.1)


@pytest.fixture(autouse=True)
def _small_figures():
    """Low resolution keeps the files quick to write; closes every figure afterwards."""
    with matplotlib.rc_context({"savefig.dpi": 60}):
        yield
    plt.close("all")


def assert_image(path) -> None:
    """A real picture: many colours, not one flat tone."""
    img = imread(path)
    assert img.ndim == 3 and img.shape[0] > 80 and img.shape[1] > 80
    rgb = img[..., :3].reshape(-1, 3)
    assert float(rgb.std()) > 0.05
    assert len(np.unique((rgb * 255).astype(np.uint8), axis=0)) > 20


def assert_no_temp_files(folder, expected) -> None:
    assert sorted(p.name for p in folder.iterdir()) == sorted(expected)


def inside(ax, xy, tol=1e-9) -> bool:
    xy = np.asarray(xy).reshape(-1, 2)
    (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
    return bool(np.all((xy[:, 0] >= x0 - tol) & (xy[:, 0] <= x1 + tol)
                       & (xy[:, 1] >= y0 - tol) & (xy[:, 1] <= y1 + tol)))


def patches(ax, prefix):
    found = [p for p in ax.patches if isinstance(p, Ellipse) and (p.get_gid() or "")
             .startswith(prefix + "-")]
    return sorted(found, key=lambda p: p.get_gid())


# ---------------------------------------------------------------------------- Fig. 4
@pytest.mark.parametrize(("model", "stroke"), CASES)
def test_plot_stroke(model, stroke, tmp_path):
    ax = figures.plot_stroke(model, stroke, ticks=20)
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == "stroke"]
    assert inside(ax, line.get_xydata())
    assert np.allclose(line.get_xydata()[0], stroke.samples[0])
    ticks = [c for c in ax.collections if isinstance(c, LineCollection) and len(c.get_segments())
             == 20]
    assert len(ticks) == 1
    # the ticks sit on the loop at t = kT/20
    mids = np.array([seg.mean(axis=0) for seg in ticks[0].get_segments()])
    assert np.allclose(mids, stroke.evaluate(np.arange(20) * stroke.period / 20))
    start = [ln for ln in ax.get_lines() if ln.get_label().startswith("start")]
    assert np.allclose(start[0].get_xydata()[0], stroke.samples[0])
    assert ax.get_xlabel().startswith(r"$\theta_1$" if model == "flapper4" else r"$\alpha_1$")
    paths = save_figure(ax.figure, tmp_path / "stroke.png", pdf=True)
    assert_image(paths[0])
    assert_no_temp_files(tmp_path, ["stroke.png", "stroke.pdf"])


def test_plot_stroke_zoom_keeps_the_loop_inside():
    ax = figures.plot_stroke("flapper4", FLAPPER, zoom=True)
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == "stroke"]
    assert inside(ax, line.get_xydata())
    assert np.ptp(ax.get_xlim()) < 3.0


# ---------------------------------------------------------------------------- Fig. 5
@pytest.mark.parametrize(("model", "stroke"), CASES)
def test_snapshot_poses_close_by_the_holonomy(model, stroke):
    """The last snapshot is the first moved by the net motion g(T) of the SE(2) holonomy."""
    motion = figures.snapshot_poses(model, stroke, ODD, count=9)
    assert motion.links.shape == (9, get_model(model).n_links, 3)
    assert np.allclose(motion.times, np.arange(9) * stroke.period / 8)
    g = holonomy(model, stroke.samples, ODD).g
    first, last = motion.links[0], motion.links[-1]
    assert np.allclose(last[:, :2], se2.compose(g, first)[:, :2], atol=1e-9, rtol=0)
    dbeta = np.angle(np.exp(1j * (last[:, 2] - se2.compose(g, first)[:, 2])))
    assert np.allclose(dbeta, 0.0, atol=1e-9)
    # at t = 0 the lab frame is the body frame
    assert np.allclose(first, figures.body_link_poses(model, stroke.samples[0], ODD))


@pytest.mark.parametrize(("model", "stroke"), CASES)
def test_plot_snapshots(model, stroke, tmp_path):
    ax = figures.plot_snapshots(model, stroke, ODD, count=9)
    m = get_model(model)
    assert ax.get_aspect() == 1.0
    for k in range(9):
        drawn = patches(ax, f"snapshot{k}")
        assert len(drawn) == m.n_links
        for e in drawn:  # ellipses to scale
            assert e.width == pytest.approx(2 * ODD.a) and e.height == pytest.approx(2 * ODD.b)
            assert inside(ax, e.center)
    ghost, last = patches(ax, "ghost"), patches(ax, "snapshot8")
    D = float(net_displacement(model, stroke.samples, ODD))
    if model == "flapper4":
        # first and last snapshots drawn in the same cell differ by the translation (0, D)
        shift = np.array([e.center for e in last]) - np.array([e.center for e in ghost])
        assert np.allclose(shift, [0.0, D], atol=1e-9, rtol=0)
        assert np.allclose([e.angle for e in last], [e.angle for e in ghost], atol=1e-7)
    else:
        g = holonomy(model, stroke.samples, ODD).g
        off = np.array(ghost[1].center)  # the middle link's centre at t = 0 is the origin
        lab = se2.act(g, np.array([e.center for e in ghost]) - off) + off
        assert np.allclose(np.array([e.center for e in last]), lab, atol=1e-9, rtol=0)
    paths = save_figure(ax.figure, tmp_path / "snap.png", pdf=True)
    assert_image(paths[0])


# ---------------------------------------------------------------------------- Fig. 6(a)
@pytest.mark.parametrize(("model", "stroke"), CASES)
def test_tips_at_start_match_link_poses(model, stroke):
    m = get_model(model)
    fr = m.frame("middle")
    phi, x, y = np.moveaxis(fr.module.link_poses(*stroke.samples[0], ODD.l), -1, 0)
    first = np.array([x[0], y[0]]) - ODD.a * np.array([np.cos(phi[0]), np.sin(phi[0])])
    last = np.array([x[-1], y[-1]]) + ODD.a * np.array([np.cos(phi[-1]), np.sin(phi[-1])])
    _, tips = figures.tip_paths(model, stroke, ODD, np.array([0.0]))
    assert np.allclose(tips[0], [first, last], atol=1e-12)
    ax = figures.plot_tips(model, stroke, ODD, dots=15)
    lines = {ln.get_gid(): ln for ln in ax.get_lines() if ln.get_gid()}
    assert np.allclose(lines["tip0"].get_xydata()[0], first)
    assert np.allclose(lines["tip1"].get_xydata()[0], last)
    for ln in lines.values():
        assert inside(ax, ln.get_xydata())
    if model == "flapper4":  # mirror symmetry about the axis
        assert np.allclose(first * [-1, 1], last)
    dots = [ln for ln in ax.get_lines() if len(ln.get_xydata()) == 15]
    assert len(dots) == 2


def test_plot_tips_image(tmp_path):
    ax = figures.plot_tips("flapper4", FLAPPER)
    assert_image(save_figure(ax.figure, tmp_path / "tips.png")[0])


# ---------------------------------------------------------------------------- Fig. 6(b)
@pytest.mark.parametrize(("model", "stroke"), CASES)
def test_plot_displacement_ends_at_D(model, stroke, tmp_path):
    ax = figures.plot_displacement(model, stroke, PAPER)
    (curve,) = [ln for ln in ax.get_lines() if ln.get_gid() == "displacement"]
    u, y = curve.get_xdata(), curve.get_ydata()
    D = float(net_displacement(model, stroke.samples))
    assert u[0] == 0.0 and u[-1] == 1.0 and y[0] == 0.0
    assert y[-1] == pytest.approx(D, abs=1e-9)
    assert inside(ax, curve.get_xydata())
    (dline,) = [ln for ln in ax.get_lines() if ln.get_label().startswith("$D =")]
    assert np.allclose(dline.get_ydata(), D)
    assert_image(save_figure(ax.figure, tmp_path / "d.png")[0])


def test_flapper_ellipse_overshoots_and_dips():
    """The middle joint of this stroke goes past D and backwards below 0 (cf. Fig. 6(b))."""
    _, y = figures.displacement_curve("flapper4", FLAPPER)
    D = float(net_displacement("flapper4", FLAPPER.samples))
    assert y.max() > D > 0 > y.min()
    ax = figures.plot_displacement("flapper4", FLAPPER)
    assert "overshoots" in ax.get_title() and "dips below 0" in ax.get_title()


# ---------------------------------------------------------------------------- movie
def test_animate_gif_frames_and_atomic(tmp_path):
    out = figures.animate("flapper4", FLAPPER, path=tmp_path / "swim.gif", strokes=2,
                          frames_per_stroke=6)
    with Image.open(out) as im:
        assert im.n_frames == 2 * 6 + 1
    assert_no_temp_files(tmp_path, ["swim.gif"])


def test_animate_errors(tmp_path, monkeypatch):
    with pytest.raises(ValueError, match="unknown movie type"):
        figures.animate("flapper4", FLAPPER, path=tmp_path / "swim.avi")
    with pytest.raises(ValueError, match="strokes"):
        figures.animate("flapper4", FLAPPER, path=tmp_path / "swim.gif", strokes=0)
    monkeypatch.setattr(figures.shutil, "which", lambda name: None)
    with pytest.raises(RuntimeError, match="ffmpeg"):
        figures.animate("flapper4", FLAPPER, path=tmp_path / "swim.mp4")
    with pytest.raises(TypeError, match="Stroke"):
        figures.plot_tips("flapper4", FLAPPER.samples)
    assert_no_temp_files(tmp_path, [])


# ---------------------------------------------------------------------------- command line
def run(*args: str):
    return CliRunner().invoke(main, list(args), catch_exceptions=False)


@pytest.mark.parametrize("command", ["stroke", "snapshots", "tips", "displacement"])
def test_cli_plot_commands(command, tmp_path):
    out = tmp_path / f"{command}.png"
    r = run("plot", command, "--ellipse", "0.4,0.3,0.6,0.4", "--samples", "64",
            "--out", str(out))
    assert r.exit_code == 0, r.output
    assert_image(out)
    assert_no_temp_files(tmp_path, [f"{command}.png", f"{command}.pdf"])


def test_cli_stroke_file_chain3_and_animate(tmp_path):
    path = CHAIN.save(tmp_path / "chain.json")
    r = run("plot", "tips", "--model", "chain3", "--stroke", str(path), "--a", "1.3",
            "--out", str(tmp_path / "tips.png"))
    assert r.exit_code == 0, r.output
    r = run("animate", "--model", "chain3", "--stroke", str(path), "--strokes", "1",
            "--frames-per-stroke", "4", "--out", str(tmp_path / "swim.gif"))
    assert r.exit_code == 0, r.output
    with Image.open(tmp_path / "swim.gif") as im:
        assert im.n_frames == 5
    assert_no_temp_files(tmp_path, ["chain.json", "tips.png", "tips.pdf", "swim.gif"])


@pytest.mark.parametrize(("args", "message"), [
    (["plot", "stroke", "--ellipse", "1,2,3", "--out", "x.png"], "--ellipse"),
    (["plot", "stroke", "--ellipse", "0.4,0.3,0.6,0.4", "--out", "x.jpg"], "--out"),
    (["plot", "stroke", "--ellipse", "0.4,0.3,0.6,0.4", "--polygon", "blob"], "--polygon"),
    (["plot", "snapshots", "--ellipse", "0.4,0.3,0.6,0.4", "--count", "1"], "--count"),
    (["plot", "tips", "--ellipse", "0.4,0.3,0.6,0.4", "--b-over-a", "2"], "b_over_a"),
    (["plot", "tips"], "exactly one of --ellipse"),
    (["animate", "--ellipse", "0.4,0.3,0.6,0.4", "--strokes", "0"], "--strokes"),
    (["animate", "--ellipse", "0.4,0.3,0.6,0.4", "--out", "x.png"], ".gif or .mp4"),
])
def test_cli_errors_name_the_input(args, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = CliRunner().invoke(main, args)
    assert r.exit_code == 2, r.output
    assert message in r.output
    assert_no_temp_files(tmp_path, [])
