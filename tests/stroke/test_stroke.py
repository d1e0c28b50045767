"""Strokes: construction, files, reversal and retiming, area, admissibility."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest
from scipy.special import ellipe

from geoflap.dynamics.displacement import displacement_line
from geoflap.geometry.reduction import reduce
from geoflap.model.params import PAPER
from geoflap.stroke.stroke import Stroke

MODEL = "flapper4"

# A smooth loop well inside the diamond whose speed varies along it (band-limited, K = 3).
MEAN = np.array([0.15, -0.1])
COS = np.array([[0.9, 0.25], [0.12, -0.08], [0.03, 0.02]])
SIN = np.array([[0.15, 0.8], [0.06, 0.1], [0.0, 0.02]])
LOOP = (MEAN, COS, SIN)
# A tilted ellipse (K = 1): its reduced-metric speed varies by a factor ~3.
_R = np.array([[math.cos(0.3), -math.sin(0.3)], [math.sin(0.3), math.cos(0.3)]])
ELLIPSE = (np.array([0.2, -0.1]), (_R @ [1.0, 0.0])[None], (_R @ [0.0, 0.7])[None])


def _theta(coeffs, t: np.ndarray, order: int = 0) -> np.ndarray:
    """Closed form of a band-limited loop (period 1) and its derivatives, (M, 2)."""
    mean, a, b = coeffs
    t = np.asarray(t, dtype=float)
    w = 2 * np.pi * np.arange(1, a.shape[0] + 1)
    ph = np.outer(t, w)
    c, s = np.cos(ph), np.sin(ph)
    if order == 0:
        return mean + c @ a + s @ b
    if order == 1:
        return (-s * w) @ a + (c * w) @ b
    return (-c * w**2) @ a + (-s * w**2) @ b


def _distance_to_loop(coeffs, points: np.ndarray) -> np.ndarray:
    """Euclidean distance from each point to the closed-form loop (Newton on the foot point)."""
    grid = np.arange(2048) / 2048
    dense = _theta(coeffs, grid)
    t = np.concatenate([
        grid[np.argmin(np.linalg.norm(chunk[:, None, :] - dense[None], axis=-1), axis=1)]
        for chunk in np.array_split(points, max(1, points.shape[0] // 512))
    ])
    for _ in range(20):
        r = _theta(coeffs, t) - points
        d1, d2 = _theta(coeffs, t, 1), _theta(coeffs, t, 2)
        t = t - np.sum(d1 * r, axis=1) / (np.sum(d1 * d1, axis=1) + np.sum(d2 * r, axis=1))
    return np.linalg.norm(_theta(coeffs, t) - points, axis=1)


@pytest.fixture(scope="module")
def loop() -> Stroke:
    return Stroke.from_fourier(MEAN, COS, SIN, n=256)


# ---------------------------------------------------------------- construction
def test_ellipse_formula():
    c, r, tilt, T = np.array([0.3, -0.4]), np.array([1.1, 0.6]), 0.7, 2.5
    s = Stroke.ellipse(c, r, tilt=tilt, n=64, period=T)
    t = np.arange(64) * T / 64
    R = np.array([[math.cos(tilt), -math.sin(tilt)], [math.sin(tilt), math.cos(tilt)]])
    local = np.stack([r[0] * np.cos(2 * np.pi * t / T), r[1] * np.sin(2 * np.pi * t / T)], -1)
    np.testing.assert_allclose(s.samples, c + local @ R.T, rtol=0, atol=1e-15)
    np.testing.assert_allclose(s.times, t, rtol=0, atol=1e-15)
    assert s.n == 64 and s.period == T
    # derivatives of the interpolant are exact for this band-limited loop
    w = 2 * np.pi / T
    v = np.stack([-r[0] * w * np.sin(w * t), r[1] * w * np.cos(w * t)], -1) @ R.T
    np.testing.assert_allclose(s.velocity, v, rtol=0, atol=1e-12)
    np.testing.assert_allclose(s.acceleration, -(w**2) * (s.samples - c), rtol=0, atol=1e-11)


@pytest.mark.parametrize("r1, r2", [(1.0, 0.5), (-1.0, 0.5), (1.0, -0.5), (-0.7, -0.4)])
def test_ellipse_direction_and_signed_area(r1, r2):
    s = Stroke.ellipse((0.2, 0.1), (r1, r2), tilt=0.3, n=64)
    assert s.area() == pytest.approx(math.pi * r1 * r2, rel=1e-13)
    assert np.sign(s.area("polygon")) == np.sign(r1 * r2)
    assert s.area("polygon") == pytest.approx(math.pi * r1 * r2, rel=1e-2)
    # angular momentum about the centre: positive = counter-clockwise
    rel = s.samples - (0.2, 0.1)
    turning = rel[:, 0] * s.velocity[:, 1] - rel[:, 1] * s.velocity[:, 0]
    assert np.all(np.sign(turning) == np.sign(r1 * r2))


def test_degenerate_ellipse_is_reciprocal():
    s = Stroke.ellipse((0.2, 0.1), (0.8, 0.0), tilt=0.5, n=64)
    assert s.area() == pytest.approx(0.0, abs=1e-15)
    assert abs(displacement_line(MODEL, s.samples)[0]) < 1e-12
    with pytest.raises(ValueError, match=r"stops"):
        s.retimed()
    with pytest.raises(ValueError, match=r"radii must not both be zero.*\(0\.0, 0\.0\)"):
        Stroke.ellipse((0, 0), (0.0, 0.0))


def test_samples_are_a_read_only_copy():
    data = Stroke.ellipse((0, 0), (1, 1), n=16).samples.copy()
    s = Stroke(data)
    data[0, 0] = 99.0
    assert s.samples[0, 0] == 1.0
    with pytest.raises(ValueError):
        s.samples[0, 0] = 2.0
    # a repeated endpoint is dropped
    assert Stroke(np.vstack([data[1:], data[1:2]])).n == 15


def test_fourier_round_trip():
    rng = np.random.default_rng(3)
    mean, a, b = rng.normal(size=2), rng.normal(size=(6, 2)), rng.normal(size=(6, 2))
    for n in (64, 65):
        s = Stroke.from_fourier(mean, a, b, n=n, period=3.0)
        c = s.fourier_coefficients(6)
        np.testing.assert_allclose(c.mean, mean, rtol=0, atol=1e-14)
        np.testing.assert_allclose(c.cos, a, rtol=0, atol=1e-13)
        np.testing.assert_allclose(c.sin, b, rtol=0, atol=1e-13)
        more = s.fourier_coefficients(n)  # harmonics the samples do not carry are zero
        assert np.all(more.cos[6:] == 0) or np.max(np.abs(more.cos[6:])) < 1e-13
        assert np.max(np.abs(more.sin[6:])) < 1e-13
        t = np.array([0.123, 1.7, 2.99])
        exact = mean + np.cos(np.outer(2 * np.pi * t / 3, np.arange(1, 7))) @ a \
            + np.sin(np.outer(2 * np.pi * t / 3, np.arange(1, 7))) @ b
        np.testing.assert_allclose(s.evaluate(t), exact, rtol=0, atol=1e-12)
    # arbitrary samples -> all coefficients -> the same samples (odd N: no Nyquist mode)
    raw = Stroke.ellipse((0, 0), (1, 0.5), n=33).samples + 0.01 * rng.normal(size=(33, 2))
    s = Stroke(raw)
    back = Stroke.from_fourier(*s.fourier_coefficients(16), n=33)
    np.testing.assert_allclose(back.samples, s.samples, rtol=0, atol=1e-14)
    with pytest.raises(ValueError, match=r"n must be > 2K = 12.*n=12"):
        Stroke.from_fourier(mean, a, b, n=12)


def test_from_samples_uniform_and_with_times():
    s = Stroke.ellipse((0.1, 0.2), (1.0, 0.6), 0.4, n=200, period=3.0)
    same = Stroke.from_samples(s.samples, 3.0, times=s.times)
    assert same == s  # times on the uniform grid keep the samples exactly
    closed = Stroke.from_samples(np.vstack([s.samples, s.samples[:1]]), 3.0,
                                 times=np.append(s.times, 3.0))
    assert closed == s
    # non-uniform times: a periodic cubic spline onto the uniform grid
    u = np.arange(200) / 200
    warp = 3.0 * (u + 0.12 * np.sin(2 * np.pi * u) / (2 * np.pi))
    data = Stroke.ellipse((0.1, 0.2), (1.0, 0.6), 0.4, n=200, period=3.0).evaluate(warp)
    got = Stroke.from_samples(data, 3.0, times=warp)
    np.testing.assert_allclose(got.samples, s.samples, rtol=0, atol=1e-7)
    got = Stroke.from_samples(data, 3.0, times=warp, n=64)
    assert got.n == 64
    np.testing.assert_allclose(got.samples, s.resampled(64).samples, rtol=0, atol=1e-7)


# ---------------------------------------------------------------- files
@pytest.mark.parametrize("suffix", [".csv", ".json"])
def test_file_round_trip(tmp_path, suffix):
    s = Stroke.ellipse((0.1, -0.2), (1.0, 0.6), 0.4, n=48, period=2.5)
    path = s.save(tmp_path / f"stroke{suffix}")
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"stroke{suffix}"]  # no temp files
    back = Stroke.load(path)
    assert back == s  # bit-exact, with the period
    text = path.read_text()
    if suffix == ".csv":
        assert "# period = 2.5" in text and "t,theta1,theta2" in text
    else:
        data = json.loads(text)
        assert data["period"] == 2.5 and len(data["t"]) == 48
    s.with_period(1.0).save(path)  # overwrite in place
    assert Stroke.load(path).period == 1.0


def test_files_with_nonuniform_times(tmp_path):
    ref = Stroke.ellipse((0.1, 0.2), (1.0, 0.6), 0.4, n=160, period=2.0)
    u = np.arange(160) / 160
    t = 2.0 * (u + 0.1 * np.sin(2 * np.pi * u) / (2 * np.pi))
    th = ref.evaluate(t)
    rows = "\n".join(f"{a!r}, {b!r}, {c!r}" for a, b, c in zip(th[:, 1].tolist(), t.tolist(),
                                                              th[:, 0].tolist(), strict=True))
    (tmp_path / "a.csv").write_text(f"# measured\n#  Period = 2.0\ntheta2, t, theta1\n{rows}\n")
    (tmp_path / "a.json").write_text(json.dumps(
        {"theta1": th[:, 0].tolist(), "theta2": th[:, 1].tolist(), "t": t.tolist(),
         "period": 2.0}))
    for name in ("a.csv", "a.json"):
        got = Stroke.load(tmp_path / name)
        assert got.period == 2.0 and got.n == 160
        np.testing.assert_allclose(got.samples, ref.samples, rtol=0, atol=1e-6)


def test_file_errors(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,theta1\n0,1\n")
    with pytest.raises(ValueError, match=r"missing column\(s\) 'theta2'"):
        Stroke.load(bad)
    bad.write_text("theta1,theta2\n0,1\n0.5,abc\n")
    with pytest.raises(ValueError, match=r"line 3, column 'theta2': 'abc' is not a number"):
        Stroke.load(bad)
    bad.write_text("# period = soon\ntheta1,theta2\n0,1\n")
    with pytest.raises(ValueError, match=r"period 'soon' is not a number"):
        Stroke.load(bad)
    bad.write_text("theta1,theta2,tau\n0,1,2\n")
    with pytest.raises(ValueError, match=r"unknown column\(s\) 'tau'"):
        Stroke.load(bad)
    js = tmp_path / "bad.json"
    js.write_text(json.dumps({"theta1": [0.0, 1.0]}))
    with pytest.raises(ValueError, match=r"missing key\(s\) 'theta2'"):
        Stroke.load(js)
    js.write_text(json.dumps({"theta1": [0.0, "x"], "theta2": [0.0, 1.0]}))
    with pytest.raises(ValueError, match=r"theta1\[1\] = 'x' is not a number"):
        Stroke.load(js)
    s = Stroke.ellipse((0, 0), (1, 1), n=16)
    with pytest.raises(ValueError, match=r"'\.txt'.*\.csv, \.json"):
        s.save(tmp_path / "s.txt")
    with pytest.raises(ValueError, match=r"'\.npy'"):
        Stroke.load(tmp_path / "s.npy")
    # times beyond the file's period
    rows = "\n".join(f"{k * 0.5},{math.cos(k)},{math.sin(k)}" for k in range(8))
    bad.write_text(f"t,theta1,theta2\n{rows}\n")
    with pytest.raises(ValueError, match=r"times\[2\] is 1\.0"):
        Stroke.load(bad)


# ---------------------------------------------------------------- input errors
def test_bad_inputs_name_the_value():
    good = Stroke.ellipse((0, 0), (1, 1), n=16).samples
    for period in (0.0, -2.0, float("nan"), "1", True):
        with pytest.raises(ValueError, match=re.escape(repr(period))):
            Stroke(good, period)
    with pytest.raises(ValueError, match=r"not a closed loop"):
        Stroke(good[:12])
    with pytest.raises(ValueError, match=r"has 5 samples per loop"):
        Stroke(good[:5])
    nan = good.copy()
    nan[3, 1] = np.nan
    with pytest.raises(ValueError, match=r"entry \(3, 1\) is nan"):
        Stroke(nan)
    with pytest.raises(ValueError, match=r"shape \(2, 16, 2\)"):
        Stroke(np.stack([good, good]))
    t = np.arange(16) / 16
    with pytest.raises(ValueError, match=r"times\[4\] = 0\.25 is followed by times\[5\] = 0\.25"):
        Stroke.from_samples(good, times=np.where(t > 0.3, t - 0.0625, t))
    with pytest.raises(ValueError, match=r"times\[15\] is 1\.5"):
        Stroke.from_samples(good, times=np.append(t[:-1], 1.5))
    with pytest.raises(ValueError, match=r"shape \(N,\) = \(16,\).*\(15,\)"):
        Stroke.from_samples(good, times=t[:-1])
    t64 = np.arange(64) / 64
    with pytest.raises(ValueError, match=r"not a closed loop.*t=0\.885938"):
        Stroke.from_samples(np.stack([t64, t64], -1), times=0.9 * t64)
    with pytest.raises(ValueError, match=r"n must be an integer >= 8.*got 4"):
        Stroke(good).resampled(4)
    with pytest.raises(ValueError, match=r"kind must be one of .*got 'riemann'"):
        Stroke(good).retimed("riemann")
    with pytest.raises(ValueError, match=r"needs the model"):
        Stroke(good).retimed("metric")
    with pytest.raises(ValueError, match=r"takes no model.*'flapper4'"):
        Stroke(good).length("euclidean", model=MODEL)
    with pytest.raises(ValueError, match=r"got 1\.5"):
        Stroke(good).shifted(1.5)
    with pytest.raises(ValueError, match=r"of must be .*got 'disc'"):
        Stroke(good).area("disc")


# ---------------------------------------------------------------- new strokes
def test_reversed_and_shifted(loop):
    r = loop.reversed()
    assert r.reversed() == loop
    np.testing.assert_array_equal(r.samples[0], loop.samples[0])
    np.testing.assert_array_equal(r.samples[1:], loop.samples[:0:-1])
    assert r.area() == pytest.approx(-loop.area(), rel=1e-14)
    d = displacement_line(MODEL, loop.samples)
    assert abs(d[0]) > 1e-3
    np.testing.assert_allclose(displacement_line(MODEL, r.samples), -d, rtol=1e-12)
    sh = loop.shifted(37)
    np.testing.assert_array_equal(sh.samples[0], loop.samples[37])
    assert loop.shifted(-3) == loop.shifted(loop.n - 3)
    assert loop.shifted(loop.n) == loop
    assert sh.area() == pytest.approx(loop.area(), rel=1e-13)
    np.testing.assert_allclose(displacement_line(MODEL, sh.samples), d, rtol=1e-12)


def test_with_period_and_resampled(loop):
    slow = loop.with_period(4.0)
    np.testing.assert_array_equal(slow.samples, loop.samples)
    np.testing.assert_allclose(slow.velocity, loop.velocity / 4.0, rtol=1e-13, atol=1e-14)
    np.testing.assert_allclose(slow.acceleration, loop.acceleration / 16.0, atol=1e-12)
    fine = loop.resampled(1000)
    assert fine.n == 1000
    np.testing.assert_allclose(fine.samples, _theta(LOOP, fine.times), rtol=0, atol=1e-13)
    np.testing.assert_allclose(fine.resampled(256).samples, loop.samples, rtol=0, atol=1e-13)


def test_length():
    assert Stroke.ellipse((0.3, 0), (0.7, 0.7), n=32).length() == pytest.approx(
        2 * math.pi * 0.7, rel=1e-14)
    a, b = 1.2, 0.5
    s = Stroke.ellipse((0, 0), (a, -b), 0.3, n=128)
    assert s.length() == pytest.approx(4 * a * ellipe(1 - (b / a) ** 2), rel=1e-13)
    assert s.reversed().length() == pytest.approx(s.length(), rel=1e-14)


def test_retimed_euclidean_keeps_loop_and_displacement(loop):
    s0 = loop.speed()
    assert s0.max() / s0.min() > 1.5  # the test loop is not already at constant speed
    r = loop.retimed()
    np.testing.assert_array_equal(r.samples[0], loop.samples[0])
    assert r.period == loop.period
    speed = r.speed()
    assert np.ptp(speed) / speed.mean() < 1e-6
    assert speed.mean() == pytest.approx(loop.length(), rel=1e-9)
    # the new samples, and the new interpolant between them, lie on the old loop
    assert _distance_to_loop(LOOP, r.samples).max() < 1e-10
    mid = r.evaluate((np.arange(r.n) + 0.5) * r.period / r.n)
    assert _distance_to_loop(LOOP, mid).max() < 1e-8
    d = displacement_line(MODEL, loop.samples)
    np.testing.assert_allclose(displacement_line(MODEL, r.samples), d, rtol=0, atol=1e-8)
    np.testing.assert_allclose(displacement_line(MODEL, r.reversed().samples), -d, rtol=0,
                               atol=1e-8)
    assert r.length() == pytest.approx(loop.length(), rel=1e-10)
    assert r.area() == pytest.approx(loop.area(), rel=1e-9)


def test_retimed_metric_constant_reduced_speed():
    stroke = Stroke.from_fourier(*ELLIPSE, n=128, period=2.0)
    before = stroke.speed("metric", model=MODEL)
    assert before.max() / before.min() > 2.0
    r = stroke.retimed("metric", model=MODEL, params=PAPER)
    assert r.n >= stroke.n and r.period == 2.0  # more samples: the retimed stroke needs them
    np.testing.assert_array_equal(r.samples[0], stroke.samples[0])
    M = reduce(MODEL, r.samples, PAPER).M
    speed = np.sqrt(np.einsum("ni,nij,nj->n", r.velocity, M, r.velocity))
    np.testing.assert_allclose(speed, r.speed("metric", model=MODEL, params=PAPER), rtol=1e-14)
    assert np.ptp(speed) / speed.mean() < 1e-6
    length = stroke.length("metric", model=MODEL)
    assert speed.mean() == pytest.approx(length / 2.0, rel=1e-9)
    assert r.length("metric", model=MODEL) == pytest.approx(length, rel=1e-9)
    assert _distance_to_loop(ELLIPSE, r.samples).max() < 1e-10
    mid = r.evaluate((np.arange(r.n) + 0.5) * r.period / r.n)
    assert _distance_to_loop(ELLIPSE, mid).max() < 1e-8
    d = displacement_line(MODEL, stroke.samples)
    assert abs(d[0]) > 1e-3
    np.testing.assert_allclose(displacement_line(MODEL, r.samples), d, rtol=0, atol=1e-8)
    np.testing.assert_allclose(displacement_line(MODEL, r.reversed().samples), -d, rtol=0,
                               atol=1e-8)
    # a stroke that is already at constant metric speed is unchanged by retiming
    again = r.retimed("metric", model=MODEL, n=r.n)
    np.testing.assert_allclose(again.samples, r.samples, rtol=0, atol=1e-9)
    # too few samples for the retimed stroke: used as given, with a warning
    with pytest.warns(RuntimeWarning, match=r"under-resolved with n=64"):
        coarse = stroke.retimed("metric", model=MODEL, n=64)
    assert coarse.n == 64


# ---------------------------------------------------------------- admissibility
def test_check_admissible_reports_indices_and_distances():
    s = Stroke.ellipse((0.0, 0.0), (3.0, 1.0), n=64)
    excess = np.maximum((np.abs(s.samples).sum(axis=1) - math.pi) / math.sqrt(2), 0)
    outside = np.flatnonzero(excess > 1e-12)
    assert 0 < outside.size < 64
    with pytest.raises(ValueError) as info:
        s.check_admissible()
    msg = str(info.value)
    assert f"{outside.size} of 64 samples" in msg
    k0 = outside[0]
    assert f"k={k0} theta=({s.samples[k0, 0]:.6g}, {s.samples[k0, 1]:.6g})" in msg
    assert f"outside by {excess[k0]:.3g}" in msg
    worst = int(re.search(r"largest excess \S+ rad at k=(\d+)", msg).group(1))
    assert excess[worst] == pytest.approx(excess.max(), rel=1e-12)
    assert f"largest excess {excess.max():.3g} rad" in msg
    got = s.check_admissible(allow_outside=True)
    np.testing.assert_allclose(got, excess, rtol=0, atol=1e-14)
    assert not s.is_admissible()
    small = Stroke.ellipse((0.0, 0.0), (2.0, 1.0), n=64)
    assert small.is_admissible()
    assert np.all(small.check_admissible() == 0)
    from geoflap.admissible.region import box

    assert not small.is_admissible(box((-1.5, -1.5), (1.5, 1.5)))
    with pytest.raises(ValueError, match=r"tol must be a number >= 0.*-1"):
        small.check_admissible(tol=-1)



def test_admissibility_is_the_interpolants():
    """All samples inside the diamond, the curve between them outside: not admissible."""
    t = 2 * np.pi * np.arange(32) / 32
    c, r = np.array([1.0, 0.9]), np.array([1.2, 0.9])
    s = Stroke(c + np.stack([r[0] * np.cos(t), r[1] * np.sin(t)], -1))
    s = Stroke(s.samples * (math.pi - 1e-9) / np.abs(s.samples).sum(axis=1).max())
    assert np.all(s.check_admissible(allow_outside=True) == 0)  # every sample inside
    assert not s.is_admissible()
    assert s.max_violation() > 1e-4
    with pytest.raises(ValueError, match="all 32 samples lie inside .* leaves it by"):
        s.check_admissible()
