"""The model contract: the frames of every model satisfy it, the group object replaces the
abelian/SE(2) branches, and a model built here from a spec (not shipped) runs through
``evaluate``, a scan on 2 worker processes and a scan on a Dask cluster."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from conftest import ellipse_samples

from geoflap.dynamics.displacement import holonomy, net_displacement, net_motion
from geoflap.dynamics.efficiency import evaluate
from geoflap.geometry import se2
from geoflap.model import (
    MODELS,
    PAPER,
    SE2,
    ChainSpec,
    Group,
    Link,
    ModelFrame,
    get_model,
    model_from_spec,
    register_model,
)
from geoflap.model.derive.specs import MODELS as SPECS
from geoflap.optimize.multistart import scan
from geoflap.optimize.scp import Problem

SMALL = {"starts": 2, "nodes": 16, "max_iter": 25, "seed": 0, "progress": False}


@pytest.fixture(scope="module")
def user_model(tmp_path_factory):
    """A three-link chain with three different links: not shipped, built from a spec."""
    import os

    os.environ.setdefault("GEOFLAP_CACHE", str(tmp_path_factory.mktemp("cache")))
    spec = ChainSpec(
        name="test-chain3-uneven",
        links=(Link(0.8, 0.08, 0.05, 1.3), Link(1.0, 0.12, 0.0, 1.0), Link(0.6, 0.05, 0.1, 0.7)),
        variables=("alpha1", "alpha2"), frame="link:2", forward="x",
    )
    return model_from_spec(spec)


def test_every_frame_satisfies_the_contract(user_model):
    for model in (*MODELS.values(), user_model):
        for fr in model.frames.values():
            assert isinstance(fr, ModelFrame)
            th = np.linspace(-0.4, 0.3, 2 * model.n_shape).reshape(2, model.n_shape)
            p = model.resolve_params(PAPER)
            out = fr.inertia_blocks(th, p, (0, 1, 2, 3))
            k, n = fr.group.k, model.n_shape
            for order, (loc, cpl, shp) in enumerate(out):
                lead = (2,) + (n,) * order
                assert loc.shape == lead + (k, k)
                assert cpl.shape == lead + (k, n)
                assert shp.shape == lead + (n, n)
            assert fr.link_poses(th, p).shape == (2, model.n_links, 3)
            for name in fr.points:
                assert fr.point(name, th, p).shape == (2, 2)


def test_blocks_derivatives_match_finite_differences(user_model):
    """Order m+1 of the blocks is the derivative of order m (central differences)."""
    fr, p = user_model.frame(), user_model.params
    th, h = np.array([0.4, -0.7]), 1e-5
    blocks = fr.inertia_blocks(th, p, (0, 1, 2, 3))
    for order in range(3):
        for j in range(2):
            e = np.zeros(2)
            e[j] = h
            up = fr.inertia_blocks(th + e, p, (order,))[0]
            dn = fr.inertia_blocks(th - e, p, (order,))[0]
            for a, b, exact in zip(up, dn, blocks[order + 1], strict=True):
                # the new derivative axis comes first (the derivatives are symmetric)
                assert np.allclose((a - b) / (2 * h), exact[j], atol=1e-7)


def test_the_catalogue_is_emitted_from_the_specs():
    for spec in SPECS:
        m = get_model(spec.name)
        assert m.description == spec.description
        assert m.shape_names == tuple(spec.shape_names)
        assert m.forward == tuple(spec.forward)
        assert m.symmetric == spec.symmetric
        # the named frames first (frames derived on demand, link:K / joint:K, may follow)
        assert tuple(m.frames)[:len(spec.frames)] == tuple(spec.frames)
        assert m.default_frame == next(iter(spec.frames))


def test_group_operations():
    y = Group(("y",))
    assert y.commutative and y.holonomy_method == "line" and not SE2.commutative
    X = np.array([0.3, -0.2, 0.5])
    Y = np.array([-0.1, 0.4, 0.2])
    assert np.allclose(y.bracket(X[1:2], Y[1:2]), 0.0)
    assert np.allclose(SE2.bracket(X, Y), [-0.5 * 0.4 + 0.2 * -0.2, 0.5 * -0.1 - 0.2 * 0.3, 0])
    assert np.allclose(y.embed(np.array([2.0])), [0, 2, 0])
    # the holonomy of small SE(2) steps is the exponential of their sum to first order
    steps = np.tile(SE2.exp(1e-4 * X), (100, 1))
    assert np.allclose(SE2.holonomy(steps), SE2.exp(1e-2 * X), atol=1e-12)
    with pytest.raises(ValueError, match="rotation row"):
        Group(("x", "beta"))
    with pytest.raises(ValueError, match="not a row"):
        y.row("x")


def test_net_motion_by_group_method_agrees_with_magnus_in_the_abelian_frame():
    """The flapper's middle frame (translation group) uses the line integral; the Magnus
    integrator on the same frame gives the same net motion."""
    m = get_model("flapper4")
    loop = ellipse_samples(0.4, 0.9, 0.5, 0.35, n=128, tilt=0.3)
    line = net_motion(m, loop, PAPER, "middle")
    lie = holonomy(m, loop, PAPER, "middle").g
    assert line[0] == 0 and line[2] == 0
    assert np.allclose(line, lie, atol=1e-10)
    assert net_displacement(m, loop) == pytest.approx(line[1], abs=1e-15)


def test_models_pickle_by_name_or_by_spec(user_model):
    assert pickle.loads(pickle.dumps(get_model("flapper4"))) is get_model("flapper4")
    clone = pickle.loads(pickle.dumps(user_model))
    assert clone is user_model  # the registered model of the same spec
    blob = pickle.dumps(user_model)
    MODELS.pop(user_model.name)
    try:
        fresh = pickle.loads(blob)  # a worker without the model: rebuilt from the spec
        assert fresh is not user_model and fresh.spec == user_model.spec
        th = np.array([0.2, 0.5])
        assert np.array_equal(fresh.frame().inertia_blocks(th, fresh.params)[0][1],
                              user_model.frame().inertia_blocks(th, user_model.params)[0][1])
    finally:
        register_model(user_model, replace=True)


def test_register_model_refuses_a_different_model_of_the_same_name(user_model):
    other = ChainSpec(name=user_model.name, links=(Link(1.0, 0.1),) * 3)
    with pytest.raises(ValueError, match="already registered"):
        register_model(model_from_spec(other, register=False))
    with pytest.raises(ValueError, match="unknown model"):
        get_model("no-such-model")


def test_user_model_evaluates(user_model):
    loop = ellipse_samples(0.3, -0.2, 0.6, 0.4, n=64)
    e = evaluate(user_model, loop, 1.0)
    assert np.isfinite(e.D) and e.D != 0 and e.W > 0 and e.E > 0
    # evaluate doubles the Magnus steps until D settles to 1e-10; net_displacement takes the
    # default step count (4th order: ~1e-11 here)
    assert e.D == pytest.approx(float(net_displacement(user_model, loop)), rel=1e-10)
    # the reversed stroke (same start) undoes the net motion: g_rev = g^-1
    rev = np.roll(loop[::-1], 1, axis=0)
    g, g_rev = net_motion(user_model, loop), net_motion(user_model, rev)
    assert np.allclose(se2.compose(g, g_rev), 0.0, atol=1e-10)


@pytest.mark.slow
def test_user_model_scans_on_two_worker_processes(user_model):
    problem = Problem(model=user_model, objective="speed", cost="energy")
    local = scan(problem, workers=1, **SMALL)
    pooled = scan(problem, workers=2, **SMALL)
    assert not local.failed and not pooled.failed
    for a, b in zip(local.results, pooled.results, strict=True):
        assert a.result.value == pytest.approx(b.result.value, rel=1e-12)
    assert math.isfinite(local.best.value)


@pytest.mark.slow
def test_user_model_scans_on_a_dask_cluster(user_model):
    distributed = pytest.importorskip("dask.distributed")
    problem = Problem(model=user_model, objective="speed", cost="energy")
    local = scan(problem, workers=1, **SMALL)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, host="127.0.0.1",
                                  protocol="tcp") as cluster:
        remote = scan(problem, scheduler=cluster.scheduler_address, **SMALL)
    assert not remote.failed, [r.error for r in remote.failed]
    for a, b in zip(local.results, remote.results, strict=True):
        assert a.result.value == pytest.approx(b.result.value, rel=1e-12)
