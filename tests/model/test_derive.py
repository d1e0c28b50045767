"""Command line, generated-code freshness, LaTeX output and the curvature figure."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
from click.testing import CliRunner
from matplotlib.image import imread

from geoflap.cli.main import main
from geoflap.dynamics.displacement import net_displacement
from geoflap.geometry.local_connection import exterior_derivative
from geoflap.geometry.reduction import reduce
from geoflap.model.derive import generate as derive
from geoflap.model.params import LinkParams
from geoflap.model.registry import get_model


def run(*args: str):
    return CliRunner().invoke(main, list(args), catch_exceptions=False)


@pytest.fixture(scope="module")
def regenerated():
    """One regeneration from the derivations, shared by the tests that need it (~15 s)."""
    return derive.generate()


@pytest.mark.slow
def test_committed_generated_code_is_fresh(regenerated):
    """Regenerating from the derivations reproduces the committed files byte for byte."""
    assert derive.stale(derive.DEFAULT_OUT, regenerated) == []


@pytest.mark.slow
def test_stale_generated_code_is_detected(regenerated, tmp_path, monkeypatch):
    for path in derive.DEFAULT_OUT.glob("*.py"):
        shutil.copy(path, tmp_path / path.name)
    target = tmp_path / "flapper4_middle.py"
    target.write_text(target.read_text().replace("c1, s1 = np.cos", "c1, s1 = 1.0 * np.cos", 1))
    monkeypatch.setattr(derive, "generate", lambda: regenerated)
    r = run("derive", "--check", "--out", str(tmp_path))
    assert r.exit_code == 1
    assert "flapper4_middle.py" in r.output


def test_generated_modules_carry_the_source_hash():
    mod_hash = derive.source_hash()
    for frame in get_model("flapper4").frames.values():
        assert frame.module.SOURCE_SHA256 == mod_hash


def test_abelian_closed_forms_match_the_block_solve():
    """The generated closed forms and the solve on the generated blocks are two routes."""
    rng = np.random.default_rng(7)
    th = rng.uniform(-1.5, 1.5, (40, 2))
    p = LinkParams(b_over_a=0.2, c=0.1, rho_s=0.7)
    mod = get_model("flapper4").frame("middle").module
    args = (th[:, 0], th[:, 1], *p.symbols())
    r = reduce("flapper4", th, p, order=1)
    loc, cpl, _ = mod.inertia_blocks(*args)
    np.testing.assert_allclose(mod.connection(*args), cpl / loc, rtol=1e-13)
    np.testing.assert_allclose(mod.reduced_metric(*args), r.M, rtol=1e-12)
    np.testing.assert_allclose(mod.exterior_derivative(*args),
                               exterior_derivative("flapper4", th, p), rtol=1e-10, atol=1e-13)


@pytest.mark.parametrize("model, frame", [("flapper4", "middle"), ("flapper4", "middle-se2"),
                                          ("flapper4", "link3"), ("chain3", "middle")])
def test_reduced_derivatives_are_differences_of_the_order_below(model, frame):
    """``dA, dM`` up to third order (generated block derivatives + Leibniz rule) against
    central differences of the order below; every derivative is symmetric in its axes."""
    th = np.random.default_rng(3).uniform(-1.2, 1.2, (6, 2))
    p = LinkParams(b_over_a=0.2, c=0.1)
    r = reduce(model, th, p, frame, order=3)
    names = (("A", "M"), ("dA", "dM"), ("ddA", "ddM"), ("dddA", "dddM"))
    eps = 1e-5
    for order in (1, 2, 3):
        lo = [reduce(model, th + s * eps * np.eye(2)[j], p, frame, order=order - 1)
              for j in (0, 1) for s in (1, -1)]
        for k, name in enumerate(names[order]):
            exact = getattr(r, name)
            below = names[order - 1][k]
            for j in (0, 1):
                fd = (getattr(lo[2 * j], below) - getattr(lo[2 * j + 1], below)) / (2 * eps)
                # the new derivative axis is the last of the derivative axes
                got = np.take(exact, j, axis=exact.ndim - 3)
                assert np.abs(got - fd).max() < 1e-8 * np.abs(exact).max(), (name, j)
        if order >= 2:
            d = getattr(r, names[order][1])
            np.testing.assert_allclose(d, np.swapaxes(d, 1, 2), rtol=0, atol=1e-12 * abs(d).max())


def test_scalar_fibre_path_and_the_extension_agree_with_the_general_path():
    """For a one-dimensional fibre (flapper4, frame middle) ``reduce`` takes a shortcut at
    orders 2 and 3, and ``lower=`` extends an order-1 result instead of recomputing it: both
    give the general Leibniz rule's numbers, and the fused generated passes the separate
    ones'."""
    from geoflap.geometry import reduction

    th = np.random.default_rng(5).uniform(-1.4, 1.4, (9, 2))
    p = LinkParams(b_over_a=0.15, c=0.05)
    mod = get_model("flapper4").frame("middle").module
    args = (th[:, 0], th[:, 1], *p.symbols())
    for got, want in zip(mod.inertia_blocks_d2_d3(*args),
                         (*mod.inertia_blocks_d2(*args), *mod.inertia_blocks_d3(*args)),
                         strict=True):
        np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13 * np.abs(want).max())
    first = reduce("flapper4", th, p, order=1)
    general = reduction._higher_general(first, *mod.inertia_blocks_d2(*args),
                                        mod.inertia_blocks_d3(*args))
    for r in (reduce("flapper4", th, p, order=3), reduce("flapper4", th, p, order=3,
                                                         lower=first)):
        for name in ("A", "M", "dA", "dM", "ddA", "ddM", "dddA", "dddM"):
            want = getattr(general, name)
            np.testing.assert_allclose(getattr(r, name), want, rtol=0,
                                       atol=1e-13 * np.abs(want).max(), err_msg=name)
    with pytest.raises(ValueError, match="order-1 result of reduce"):
        reduce("flapper4", th, p, order=3, lower=reduction.Reduced(first.A, first.M))


def test_latex_document(tmp_path):
    out = tmp_path / "derived.tex"
    r = run("derive", "--latex", str(out))
    assert r.exit_code == 0, r.output
    text = out.read_text()
    assert text.startswith("\\documentclass")
    assert text.rstrip().endswith("\\end{document}")
    for needle in ("Lagrangian", "flapper4, frame middle", "chain3", "A_1 =", "F = -dA",
                   "M_{11}"):
        assert needle in text


def test_connection_json_matches_the_library():
    r = run("connection", "--model", "flapper4", "--frame", "link3", "--at", "0.3,-0.2",
            "--b-over-a", "0.2", "--json")
    assert r.exit_code == 0, r.output
    out = json.loads(r.output)
    assert set(out) >= {"A", "dA", "DA", "M"}
    p = LinkParams(b_over_a=0.2)
    th = np.array([0.3, -0.2])
    np.testing.assert_allclose(out["A"], reduce("flapper4", th, p, "link3").A, rtol=1e-14)
    assert np.shape(out["A"]) == (3, 2) and np.shape(out["DA"]) == (3,)
    r = run("connection", "--at", "0.3,-0.2", "--json")
    out = json.loads(r.output)
    assert np.shape(out["A"]) == (1, 2) and "DA" not in out


def test_evaluate_json_and_errors():
    r = run("evaluate", "--ellipse", "0.4,0.3,0.6,0.4", "--period", "2", "--json")
    assert r.exit_code == 0, r.output
    out = json.loads(r.output)
    assert set(out) >= {"D", "W", "delta", "net_rotation", "admissible"}
    t = np.arange(256) / 256
    s = np.stack([0.4 + 0.6 * np.cos(2 * np.pi * t), 0.3 + 0.4 * np.sin(2 * np.pi * t)], -1)
    assert out["D"] == pytest.approx(float(net_displacement("flapper4", s)), rel=1e-12)
    assert out["delta"] == pytest.approx(out["W"] / abs(out["D"]), rel=1e-12)
    r = CliRunner().invoke(main, ["evaluate", "--ellipse", "0.4,0.3,0.6,0"])
    assert r.exit_code != 0 and "degenerate stroke" in r.output
    r = CliRunner().invoke(main, ["evaluate", "--ellipse", "2,2,0.6,0.4"])
    assert r.exit_code != 0 and "outside" in r.output
    r = CliRunner().invoke(main, ["evaluate", "--ellipse", "2,2,0.6,0.4", "--allow-outside"])
    assert r.exit_code == 0
    r = CliRunner().invoke(main, ["evaluate", "--ellipse", "0,0,1,1", "--rho-f", "-1"])
    assert r.exit_code != 0 and "rho_f" in r.output and "-1" in r.output
    r = CliRunner().invoke(main, ["evaluate", "--ellipse", "0,0,1"])
    assert r.exit_code != 0 and "'0,0,1'" in r.output
    r = CliRunner().invoke(main, ["evaluate", "--model", "fish", "--ellipse", "0,0,1,1"])
    assert r.exit_code != 0 and "fish" in r.output


def test_evaluate_reads_a_stroke_file(tmp_path):
    from geoflap.stroke.stroke import Stroke

    s = Stroke.ellipse([0.2, -0.4], [0.5, 0.3], tilt=0.4, n=128, period=1.5)
    path = s.save(tmp_path / "stroke.json")
    out = json.loads(run("evaluate", "--stroke", str(path), "--json").output)
    ref = json.loads(run("evaluate", "--ellipse", "0.2,-0.4,0.5,0.3,0.4", "--samples", "128",
                         "--period", "1.5", "--json").output)
    for key in ("D", "W", "delta"):
        assert out[key] == pytest.approx(ref[key], rel=1e-12)


@pytest.mark.parametrize("model", ["flapper4", "chain3"])
def test_curvature_map_png(tmp_path, model):
    out = tmp_path / "F.png"
    r = run("curvature", "--model", model, "--grid", "81", "--out", str(out))
    assert r.exit_code == 0, r.output
    img = imread(out)
    assert img.shape[0] > 300 and img.shape[1] > 300
    assert img[..., :3].std() > 0.05  # not blank
    assert out.with_suffix(".pdf").exists()
    # red (F > 0) and blue (F < 0) both appear: the map is of a sign-changing field
    rgb = img[..., :3]
    assert np.any((rgb[..., 0] > 0.6) & (rgb[..., 2] < 0.4))
    assert np.any((rgb[..., 2] > 0.6) & (rgb[..., 0] < 0.4))


def test_curvature_bad_options():
    r = CliRunner().invoke(main, ["curvature", "--row", "z", "--out", "/tmp/x.png"])
    assert r.exit_code != 0 and "'z'" in r.output
    r = CliRunner().invoke(main, ["curvature", "--polygon", "hexagon", "--out", "/tmp/x.png"])
    assert r.exit_code != 0 and "hexagon" in r.output
