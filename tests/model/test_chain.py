"""Any swimmer: model files, chains derived on demand, n-dimensional shape spaces.

The flapper written as a model file must be the shipped ``flapper4``; a 5-link chain of five
different links is checked against the independent reference (``tests/reference.py``: full
lab-frame Lagrangian, no symmetry, ``solve_ivp`` at zero momentum).
"""

from __future__ import annotations

import numpy as np
import pytest
import reference as ref
from conftest import ellipse_samples

from geoflap.dynamics.displacement import (
    displacement_line,
    holonomy,
    net_displacement,
    net_motion,
)
from geoflap.dynamics.efficiency import evaluate
from geoflap.dynamics.torque import energy_cost, torque_effort
from geoflap.geometry import se2
from geoflap.geometry.local_connection import connection, curvature_components, total_curvature
from geoflap.geometry.reduction import reduce
from geoflap.model import PAPER, ChainSpec, Link, get_model, load_spec, model_from_spec, parse_spec
from geoflap.model import chain as chain_module

FLAPPER_TOML = """
name = "flapper-file"
fluid_density = 1.0
[[links]]
a = 1.0
b = 0.1
[[links]]
a = 1.0
b = 0.1
[[links]]
a = 1.0
b = 0.1
[[links]]
a = 1.0
b = 0.1
[shape]
variables = ["theta1", "theta2"]
joints = [[1, 0], [0, 1], [1, 0]]
[frame]
kind = "joint"
index = 2
forward = "y"
"""

#: (a, b, c, rho_s) of five different links
UNEVEN = ((0.7, 0.07, 0.05, 1.2), (1.0, 0.15, 0.0, 0.8), (0.9, 0.05, 0.1, 1.0),
          (1.2, 0.2, 0.02, 0.5), (0.5, 0.08, 0.0, 2.0))
RHO_F = 0.9


@pytest.fixture(scope="module", autouse=True)
def cache(tmp_path_factory):
    import os

    os.environ.setdefault("GEOFLAP_CACHE", str(tmp_path_factory.mktemp("cache")))


@pytest.fixture(scope="module")
def flapper_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("models") / "flapper.toml"
    path.write_text(FLAPPER_TOML)
    return path


@pytest.fixture(scope="module")
def chain5():
    spec = ChainSpec(name="uneven5", links=tuple(Link(*k) for k in UNEVEN),
                     fluid_density=RHO_F, frame="link:3")
    return model_from_spec(spec)


def ref_chain5(frame: str = "link:3") -> ref.RefModel:
    kind, index = frame.split(":")
    chain = ref.Chain.uneven(UNEVEN, rho_f=RHO_F, base=0)
    return ref.RefModel(chain, np.eye(4), {frame: ref.FrameSpec(kind, int(index) - 1)},
                        {frame: ref.FrameSpec(kind, int(index) - 1)})


def stroke4(n: int, centre=(0.3, -0.2, 0.4, 0.1), seed: int = 3):
    """A smooth loop in 4-D shape space: centre + u cos 2 pi t + v sin 2 pi t + w cos 4 pi t."""
    rng = np.random.default_rng(seed)
    u, v, w = 0.5 * rng.standard_normal((3, 4))
    w *= 0.3

    def s(t):
        t = np.asarray(t)[..., None]
        return (np.asarray(centre) + u * np.cos(2 * np.pi * t) + v * np.sin(2 * np.pi * t)
                + w * np.cos(4 * np.pi * t))

    def sdot(t):
        t = np.asarray(t)[..., None]
        return 2 * np.pi * (-u * np.sin(2 * np.pi * t) + v * np.cos(2 * np.pi * t)
                            - 2 * w * np.sin(4 * np.pi * t))

    return s(np.arange(n) / n), s, sdot


# ----------------------------------------------------------------------- the flapper file
def test_flapper_file_is_the_shipped_flapper(flapper_file):
    m = get_model(str(flapper_file))
    shipped = get_model("flapper4")
    assert m.name == "flapper-file" and m.shape_names == ("theta1", "theta2")
    th = np.random.default_rng(1).uniform(-1.2, 1.2, (20, 2))
    for mine, theirs in (("joint:2", "middle-se2"), ("link:3", "link3")):
        A, A0 = connection(m, th, frame=mine), connection(shipped, th, frame=theirs)
        assert np.abs(A - A0).max() < 1e-13
        r, r0 = reduce(m, th, frame=mine, order=3), reduce(shipped, th, frame=theirs, order=3)
        for key in ("M", "dM", "ddM", "dddM", "dA", "ddA", "dddA"):
            assert np.abs(getattr(r, key) - getattr(r0, key)).max() < 1e-11, key
        assert np.abs(total_curvature(m, th, frame=mine)
                      - total_curvature(shipped, th, frame=theirs)).max() < 1e-11
    # the abelian reduction is the y row of the joint:2 frame
    assert np.abs(connection(m, th)[..., 1:2, :] - connection(shipped, th)).max() < 1e-13
    loop = ellipse_samples(0.5, 1.0, 0.6, 0.4, n=96, tilt=0.4)
    e, e0 = evaluate(m, loop, 1.0), evaluate(shipped, loop, 1.0)
    assert e.D == pytest.approx(float(e0.D), rel=1e-10)
    assert e.W == pytest.approx(float(e0.W), rel=1e-12)
    assert e.E == pytest.approx(float(e0.E), rel=1e-12)
    assert e.net_rotation == pytest.approx(float(e0.net_rotation), abs=1e-12)


def test_free_four_link_chain_with_a_symmetric_stroke_is_the_flapper():
    """Free chain (shape = the three joint angles) driven by (theta1, theta2, theta1): the
    flapper's D, no net rotation, no sideways motion in the joint:2 frame."""
    spec = ChainSpec(name="free4", links=(Link(1.0, 0.1),) * 4, frame="joint:2")
    m = model_from_spec(spec)
    assert m.n_shape == 3
    loop = ellipse_samples(0.5, 1.0, 0.6, 0.4, n=96, tilt=0.4)
    sym = np.stack([loop[:, 0], loop[:, 1], loop[:, 0]], axis=-1)
    g = net_motion(m, sym)
    assert g[1] == pytest.approx(float(net_displacement("flapper4", loop)), rel=1e-10)
    assert abs(g[0]) < 1e-12 and abs(g[2]) < 1e-12
    # W of the free chain = W of the flapper: tau_flapper = P^T tau_free
    T = 1.3
    tau_free = reduce(m, sym, order=1)
    from geoflap.dynamics.torque import torques_from

    tq = torques_from(tau_free, sym, T)
    P = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    W_map = T * np.mean(np.sum((tq @ P) ** 2, axis=-1))
    assert W_map == pytest.approx(float(torque_effort("flapper4", loop, T)), rel=1e-12)


# ------------------------------------------------------------- 5 different links vs reference
def test_chain5_connection_and_metric_against_reference(chain5):
    rm = ref_chain5()
    rng = np.random.default_rng(7)
    for s in rng.uniform(-1.0, 1.0, (6, 4)):
        A = connection(chain5, s)
        assert np.abs(A - rm.connection(s, "link:3")).max() < 1e-9
        assert np.abs(reduce(chain5, s).M - rm.reduced_metric(s)).max() < 1e-9


def test_chain5_metric_does_not_depend_on_the_frame_and_connections_are_related(chain5):
    s = np.random.default_rng(2).uniform(-1.0, 1.0, (8, 4))
    M = reduce(chain5, s).M
    for frame in ("link:1", "joint:2", "joint:4", "link:5"):
        assert np.abs(reduce(chain5, s, frame=frame).M - M).max() < 1e-11
        rm = ref_chain5(frame)
        assert np.abs(connection(chain5, s[0], frame=frame)
                      - rm.connection(s[0], frame)).max() < 1e-9


@pytest.mark.slow
def test_chain5_net_motion_and_effort_against_reference(chain5):
    n, T = 128, 1.0
    samples, s_fn, sdot_fn = stroke4(n)
    rm = ref_chain5()
    net = ref.net_motion_solve_ivp(rm.chain, s_fn, sdot_fn, T, points=rm.points)
    p0, p1 = net.points["link:3"]
    expected = ref.relative_pose(p0, p1)
    g = net_motion(chain5, samples)
    assert np.abs(g - expected).max() < 1e-9
    tq = ref.joint_torques(rm.chain, s_fn, sdot_fn, T, n=n)
    assert np.abs(tq.tau[:, :3]).max() < 1e-8  # zero momentum: no force on the group
    W_ref = T * np.mean(np.sum(tq.tau[:, 3:] ** 2, axis=-1))
    assert float(torque_effort(chain5, samples, T)) == pytest.approx(W_ref, rel=1e-9)
    E_ref = T * np.mean(2 * tq.energy)
    assert float(energy_cost(chain5, samples, T)) == pytest.approx(E_ref, rel=1e-9)


def test_chain5_net_motion_in_two_frames_is_related_by_conjugation(chain5):
    """``g_b = h^-1 g_a h`` with ``h`` the pose of frame b in frame a at the stroke's start."""
    samples, _, _ = stroke4(96)
    ga = holonomy(chain5, samples, frame="link:3", steps=2048).g
    fa, fb = chain5.frame("link:3"), chain5.frame("joint:1")
    p = chain5.params
    # pose of the joint:1 frame in link:3 coordinates at s(0): its origin is joint 1 and its
    # axis the mean angle of links 1 and 2
    poses = fa.link_poses(samples[0], p)
    h = np.array([*fa.point("joint1", samples[0], p), 0.5 * (poses[0, 0] + poses[1, 0])])
    gb = holonomy(chain5, samples, frame=fb, steps=2048).g
    hinv = se2.compose(np.array([0.0, 0.0, -h[2]]), np.array([-h[0], -h[1], 0.0]))
    assert np.abs(se2.compose(se2.compose(hinv, ga), h) - gb).max() < 1e-11


def test_lie_group_integrator_converges_at_fourth_order(chain5):
    samples, _, _ = stroke4(64)
    exact = holonomy(chain5, samples, steps=2048).g
    errs = [np.abs(holonomy(chain5, samples, steps=k).g - exact).max() for k in (32, 64, 128)]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 3.7), orders


def test_curvature_components_n_dimensional(chain5):
    """``DA_ij`` antisymmetric; in the plane (i, j) the area rule approximates the holonomy of a
    small loop: ``log g ~ -eps^2 pi DA_ij`` for a circle of radius eps."""
    s0 = np.array([0.3, -0.4, 0.2, 0.5])
    F = curvature_components(chain5, s0)
    assert F.shape == (4, 4, 3)
    assert np.abs(F + np.swapaxes(F, 0, 1)).max() < 1e-14
    t = np.arange(64) / 64
    for i, j in ((0, 1), (1, 3), (0, 2)):
        for eps in (0.02,):
            loop = np.tile(s0, (64, 1))
            loop[:, i] += eps * np.cos(2 * np.pi * t)
            loop[:, j] += eps * np.sin(2 * np.pi * t)
            g = se2.log(holonomy(chain5, loop).g)
            assert np.abs(g + np.pi * eps**2 * F[i, j]).max() < 5 * eps**3


def test_line_integral_first_order_for_n_dimensional_loops(chain5):
    samples, _, _ = stroke4(64)
    line = displacement_line(chain5, samples)
    assert line.shape == (3,)
    assert np.abs(line[2] - net_motion(chain5, samples)[2]) < 1e-12  # rotation is abelian


# ----------------------------------------------------------------------- files and cache
def test_bad_files_name_key_value_and_what_is_allowed(tmp_path):
    good = {"links": [{"a": 1.0, "b": 0.1}, {"a": 1.0, "b": 0.1}]}
    assert parse_spec(good).n_shape == 1
    cases = [
        ({"links": []}, "links"),
        ({"links": [{"a": 1.0, "b": 0.1}]}, "at least 2"),
        ({"links": [{"a": 1.0, "b": 1.2}, {"a": 1.0, "b": 0.1}]}, "b must satisfy 0 < b < a"),
        ({"links": [{"a": 1.0, "b": float("nan")}, {"a": 1.0, "b": 0.1}]}, "finite"),
        ({"links": [{"a": 1.0}, {"a": 1.0, "b": 0.1}]}, "missing key 'b'"),
        ({**good, "shape": {"joints": [[1, 0], [0, 1]]}}, "shape.joints must be a matrix of 1"),
        ({**good, "frame": {"kind": "joint", "index": 3}}, "joint index must be in 1..1"),
        ({**good, "frame": {"kind": "hinge"}}, "frame.kind must be 'link' or 'joint'"),
        ({**good, "colour": "red"}, "unknown key colour"),
        ({"links": [{"a": 1.0, "b": 0.1, "mass": 2}, {"a": 1.0, "b": 0.1}]}, "unknown key mass"),
    ]
    for data, message in cases:
        with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")
                           .replace(".", r"\.").replace("+", r"\+")):
            parse_spec(data)
    bad = tmp_path / "bad.toml"
    bad.write_text("[[links]\n")
    with pytest.raises(ValueError, match="not valid TOML"):
        load_spec(bad)
    with pytest.raises(ValueError, match="does not exist"):
        get_model(str(tmp_path / "missing.toml"))


def test_derivation_is_cached_and_reused(tmp_path, monkeypatch):
    monkeypatch.setenv("GEOFLAP_CACHE", str(tmp_path))
    chain_module._load.cache_clear()
    before = len(chain_module.DERIVATION_SECONDS)
    chain_module.derived_module(3, "joint:1")
    assert len(chain_module.DERIVATION_SECONDS) == before + 1
    files = list((tmp_path / "models").glob("chain3_joint1_*.py"))
    assert len(files) == 1
    chain_module._load.cache_clear()
    chain_module.derived_module(3, "joint:1")  # from the file: no new derivation
    assert len(chain_module.DERIVATION_SECONDS) == before + 1
    chain_module._load.cache_clear()


def test_file_model_refuses_other_identical_link_params(chain5):
    from geoflap.model import LinkParams

    with pytest.raises(ValueError, match="sets its 5 links"):
        reduce(chain5, np.zeros(4), LinkParams(a=2.0))
    assert np.array_equal(reduce(chain5, np.zeros(4), PAPER).M, reduce(chain5, np.zeros(4)).M)


def test_cli_takes_a_model_file_and_a_frame(flapper_file):
    import json

    from click.testing import CliRunner

    from geoflap.cli.main import main

    run = CliRunner().invoke(main, ["connection", "--model", str(flapper_file), "--at", "0.3,0.9",
                                    "--frame", "link:3", "--json"])
    assert run.exit_code == 0, run.output
    out = json.loads(run.output)
    assert out["frame"] == "link:3" and out["rows"] == ["x", "y", "beta"]
    expected = connection("flapper4", np.array([0.3, 0.9]), frame="link3")
    assert np.abs(np.array(out["A"]) - expected).max() < 1e-13
    bad = CliRunner().invoke(main, ["connection", "--model", str(flapper_file), "--at", "0.3,0.9",
                                    "--frame", "joint:9"])
    assert bad.exit_code == 2 and "joint index must be in 1..3" in bad.output


def test_the_documented_model_file_parses():
    """The full example of docs/models.md is a valid model file."""
    import re
    import tomllib
    from pathlib import Path

    text = (Path(__file__).parents[2] / "docs" / "models.md").read_text()
    block = re.search(r"```toml\n(.*?)```", text, re.S).group(1)
    spec = parse_spec(tomllib.loads(block))
    assert spec.n_links == 5 and spec.n_shape == 4 and spec.frame == "link:3"
    assert spec.links[2].density == 2.0 and spec.links[1].c == 0.05


@pytest.mark.slow
def test_flapper_file_in_its_abelian_frame_has_the_shipped_optimum(flapper_file, tmp_path):
    """With frame.rows = ["y"] the file is the shipped flapper's exact 1-D reduction: the same
    numbers and the same optimal stroke."""
    from geoflap.optimize import Options, Problem, optimize_stroke
    from geoflap.stroke.stroke import Stroke

    text = FLAPPER_TOML.replace('name = "flapper-file"', 'name = "flapper-y"').replace(
        'forward = "y"', 'forward = "y"\nrows = ["y"]')
    path = tmp_path / "flapper_y.toml"
    path.write_text(text)
    m = get_model(str(path))
    fr = m.frame()
    assert fr.group.rows == ("y",) and fr.group.commutative
    th = np.random.default_rng(5).uniform(-1.2, 1.2, (20, 2))
    r, r0 = reduce(m, th, order=3), reduce("flapper4", th, order=3)
    for key in ("A", "M", "dA", "dM", "ddA", "ddM", "dddA", "dddM"):
        assert np.abs(getattr(r, key) - getattr(r0, key)).max() < 1e-11, key
    loop = ellipse_samples(0.5, 1.0, 0.6, 0.4, n=96, tilt=0.4)
    e, e0 = evaluate(m, loop, 1.0), evaluate("flapper4", loop, 1.0)
    assert e.D == pytest.approx(float(e0.D), rel=1e-12)
    assert e.W == pytest.approx(float(e0.W), rel=1e-12)
    start = Stroke.ellipse([0.3, 0.9], [0.6, 0.4], n=24)
    a = optimize_stroke(Problem(model=m, objective="speed"), start,
                        options=Options(max_iter=60))
    b = optimize_stroke(Problem(model="flapper4", objective="speed"), start,
                        options=Options(max_iter=60))
    assert a.status == b.status and a.iterations == b.iterations
    assert a.value == pytest.approx(b.value, rel=1e-9)
    assert np.abs(a.stroke.samples - b.stroke.samples).max() < 1e-7


def test_translation_frame_of_an_asymmetric_chain_is_refused():
    spec = ChainSpec(name="lopsided", links=(Link(1.0, 0.1), Link(0.5, 0.1), Link(1.0, 0.1),
                                             Link(1.0, 0.1)),
                     joints=((1, 0), (0, 1), (1, 0)), frame="joint:2", forward="y", rows=("y",))
    with pytest.raises(ValueError, match="symmetric about that axis"):
        model_from_spec(spec, register=False)


def test_shipped_models_derive_link_and_joint_frames_on_demand():
    """Every shipped model also has the frames link:K / joint:K (derived, identical links
    with the given parameters); they agree with the generated frames."""
    from geoflap.model import LinkParams

    p = LinkParams(b_over_a=0.2, c=0.1, rho_s=1.5)
    th = np.random.default_rng(4).uniform(-1.0, 1.0, (10, 2))
    for model, derived, generated in (("flapper4", "joint:2", "middle-se2"),
                                      ("flapper4", "link:3", "link3"),
                                      ("chain3", "link:2", "middle")):
        a = reduce(model, th, p, frame=derived, order=2)
        b = reduce(model, th, p, frame=generated, order=2)
        for key in ("A", "M", "dA", "ddM"):
            assert np.abs(getattr(a, key) - getattr(b, key)).max() < 1e-11, (model, key)
    with pytest.raises(ValueError, match="unknown frame 'joint:4'.*'middle'"):
        get_model("flapper4").frame("joint:4")


def test_free_motion_of_an_n_dimensional_chain_conserves_energy(chain5):
    """The variational integrator in a 4-D shape space: unforced, the discrete energy stays
    within O(h^2) of its start and the error falls at second order."""
    from geoflap.dynamics.simulation import simulate

    s0 = np.array([0.2, -0.3, 0.4, 0.1])
    v0 = np.array([0.5, 0.2, -0.4, 0.3])
    drift = []
    for steps in (50, 100):
        tr = simulate(chain5, s0, v0, 1.0, steps)
        assert tr.shapes.shape == (steps + 1, 4) and tr.poses.shape == (steps + 1, 3)
        drift.append(np.ptp(tr.energy) / tr.energy.mean())
    assert drift[1] < drift[0] / 3 and drift[1] < 1e-3, drift
