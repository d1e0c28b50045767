"""The SCP's QP: the node-face active-set solver against OSQP, and its KKT conditions."""

from __future__ import annotations

import sys

import numpy as np
import osqp
import pytest
import scipy.sparse as sparse

import geoflap.optimize.qp as sub
from geoflap.admissible.region import Polygon, diamond

N = 12


def _qp(seed: int, G: np.ndarray, rho: float = 0.3, equality: bool = False):
    """A random QP of the SCP's form: dense positive definite ``H`` (one soft direction),
    box ``rho``, the polygon rows with random positive slacks at every node, and the dense
    row ``a . d >= lo`` (or ``= lo``)."""
    rng = np.random.default_rng(seed)
    n2, m = 2 * N, G.shape[0]
    B = rng.standard_normal((n2, n2))
    H = B @ B.T / n2 + np.diag(rng.uniform(0.05, 2.0, n2))
    c = 2.0 * rng.standard_normal(n2)
    slack = rng.uniform(0.0, 0.4, (N, m))
    slack[rng.random((N, m)) < 0.2] = 0.0  # nodes on an edge
    row = rng.standard_normal(n2)
    lo = -0.3 if not equality else 0.2
    lower = np.concatenate([np.full(n2, -rho), np.full(N * m, -np.inf), [lo]])
    upper = np.concatenate([np.full(n2, rho), slack.ravel(), [lo if equality else np.inf]])
    return H, c, lower, upper, row


def _reference(H, c, G, lower, upper, row):
    """OSQP at a tight tolerance on the same QP: ``(x, y, A)``."""
    qp = sub.NodeQP(N, G)
    A = qp.A.toarray()
    A[-1] = row
    solver = osqp.OSQP()
    solver.setup(sparse.csc_matrix(np.triu(H)), c, sparse.csc_matrix(A), lower, upper,
                 verbose=False, eps_abs=1e-12, eps_rel=1e-12, max_iter=200000, polishing=True)
    res = solver.solve(raise_error=False)
    assert res.info.status_val == 1
    return res.x, res.y, A


def _kkt(step, H, c, A, lower, upper):
    """Largest violation of primal feasibility, multiplier signs, complementarity and
    stationarity ``H x + c + A^T y = 0`` (OSQP's convention)."""
    x, y = step.x, step.y
    Ax = A @ x
    scale = max(1.0, float(np.abs(c).max()))
    feas = max(float(np.max(Ax - upper)), float(np.max(lower - Ax)), 0.0)
    # y > 0 only at an upper bound, y < 0 only at a lower one (signs and complementarity)
    slack_up = np.where(np.isfinite(upper), upper - Ax, np.inf)
    slack_lo = np.where(np.isfinite(lower), Ax - lower, np.inf)
    up, down = np.maximum(y, 0.0), np.maximum(-y, 0.0)
    sign = max(float(np.max(np.where(np.isfinite(upper), 0.0, up))),
               float(np.max(np.where(np.isfinite(lower), 0.0, down))))
    with np.errstate(invalid="ignore"):
        comp = float(np.nanmax(np.concatenate([np.where(up > 0, up * slack_up, 0.0),
                                               np.where(down > 0, down * slack_lo, 0.0)])))
    stat = float(np.max(np.abs(H @ x + c + A.T @ y))) / scale
    return feas, sign, comp, stat


@pytest.mark.parametrize("polygon", ["diamond", "pentagon"])
def test_face_step_matches_osqp_and_satisfies_kkt(polygon):
    G = diamond().G if polygon == "diamond" else Polygon.from_vertices(
        [(1.0, 0.0), (0.3, 1.0), (-0.9, 0.6), (-0.8, -0.7), (0.4, -1.0)]).G
    G = np.array(G)
    settled = 0
    for seed in range(12):
        H, c, lower, upper, row = _qp(seed, G)
        x_ref, _, A = _reference(H, c, G, lower, upper, row)
        step = sub.face_step(H, c, G, lower, upper, row, np.zeros(A.shape[0]), rounds=40)
        if step is None:
            continue
        settled += 1
        assert np.max(np.abs(step.x - x_ref)) < 1e-6
        assert sub.decrease(H, c, step.x) == pytest.approx(sub.decrease(H, c, x_ref),
                                                           rel=1e-9, abs=1e-12)
        feas, sign, comp, stat = _kkt(step, H, c, A, lower, upper)
        assert feas < 1e-9 and sign < 1e-12 and comp < 1e-8 and stat < 1e-9
    assert settled >= 9  # from the empty working set, with up to 40 rounds


def test_face_step_holds_an_equality_row():
    """The dense row as an equality (the distance objective's form): held exactly, and the
    same solution as OSQP's, whenever the iteration settles from the empty working set (it
    settles less often than with the inequality: 22 of the first 40 of these QPs)."""
    G = np.array(diamond().G)
    settled = 0
    for seed in range(12):
        H, c, lower, upper, row = _qp(seed, G, equality=True)
        step = sub.face_step(H, c, G, lower, upper, row, np.zeros(lower.size), rounds=40)
        if step is None:
            continue
        settled += 1
        x_ref, _, A = _reference(H, c, G, lower, upper, row)
        assert row @ step.x == pytest.approx(0.2, abs=1e-12)
        assert np.max(np.abs(step.x - x_ref)) < 1e-6
        feas, sign, comp, stat = _kkt(step, H, c, A, lower, upper)
        assert feas < 1e-9 and sign < 1e-12 and comp < 1e-8 and stat < 1e-9
    assert settled >= 4


def test_face_step_from_its_own_multipliers_settles_in_one_round():
    G = np.array(diamond().G)
    H, c, lower, upper, row = _qp(5, G)
    first = sub.face_step(H, c, G, lower, upper, row, np.zeros(lower.size), rounds=40)
    assert first is not None
    again = sub.face_step(H, c, G, lower, upper, row, first.y, rounds=1)
    assert again is not None and "1 rounds" in again.status
    assert np.array_equal(again.x, first.x)


def test_face_step_refuses_a_model_that_is_not_convex_on_the_face():
    G = np.array(diamond().G)
    H, c, lower, upper, row = _qp(1, G)
    H = H - 3.0 * np.max(np.linalg.eigvalsh(H)) * np.outer(np.ones(2 * N), np.ones(2 * N)) / (
        2 * N)
    assert np.linalg.eigvalsh(H)[0] < 0
    with pytest.raises(sub.Indefinite):
        sub.face_step(H, c, G, lower, upper, row, np.zeros(lower.size))


def test_osqp_fallback_gives_the_same_solution(monkeypatch):
    """When the warm-started face iteration does not settle, OSQP's active set restarts it:
    the step is the same exact solution."""
    G = np.array(diamond().G)
    H, c, lower, upper, row = _qp(7, G)
    x_ref, _, _ = _reference(H, c, G, lower, upper, row)
    real = sub.face_step
    calls = []

    def first_fails(*args, rounds=6):
        calls.append(rounds)
        return None if len(calls) == 1 else real(*args, rounds=rounds)

    monkeypatch.setattr(sub, "face_step", first_fails)
    qp = sub.NodeQP(N, G)
    step = qp.solve(H, c, lower, upper, row, None, lambda: H)
    assert len(calls) == 2 and step.ok and "refined on the node faces" in step.status
    assert np.max(np.abs(step.x - x_ref)) < 1e-6


def test_osqp_notices_are_silenced_around_its_calls_only(monkeypatch, capsys):
    """OSQP prints notices to ``sys.stdout`` whatever ``verbose`` says ("Polishing not needed"
    when no constraint is active): :class:`NodeQP` silences them during its OSQP calls, and
    ``sys.stdout`` is the caller's before and after (``--json`` output stays one object)."""
    solver = osqp.OSQP()
    solver.setup(sparse.csc_matrix(np.eye(2)), np.array([0.1, -0.1]),
                 sparse.csc_matrix(np.eye(2)), -np.ones(2), np.ones(2), verbose=False,
                 polishing=True)
    solver.solve(raise_error=False)
    assert "polishing" in capsys.readouterr().out.lower()  # the premise
    G = np.array(diamond().G)
    n2, m = 2 * N, G.shape[0]
    H, c = np.eye(n2), 0.01 * np.ones(n2)  # interior solution: nothing active
    lower = np.concatenate([np.full(n2, -1.0), np.full(N * m, -np.inf), [-1.0]])
    upper = np.concatenate([np.full(n2, 1.0), np.full(N * m, 1.0), [np.inf]])
    monkeypatch.setattr(sub, "face_step", lambda *args, rounds=6: None)
    qp = sub.NodeQP(N, G)
    qp.polish = True
    before = sys.stdout
    step = qp.solve(H, c, lower, upper, np.ones(n2), None, lambda: H)
    assert step.ok and qp.osqp_calls == 1
    np.testing.assert_allclose(step.x, -c, atol=1e-3)
    assert sys.stdout is before
    assert capsys.readouterr().out == ""
    print("still connected")
    assert capsys.readouterr().out == "still connected\n"
