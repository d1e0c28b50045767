"""Benchmark: geoflap's SCP against SLSQP and IPOPT on the same discretised speed problem.

    python experiments/bench_optimizer.py [--nodes 48] [--starts 4] [--repeat 5] [--no-profile]
    python experiments/bench_optimizer.py --scaling [N ...]

Needs the ``bench`` extra (``casadi``). The problem, identical for all solvers: decision ``q``
(N nodes, period 1), objective ``f(q) = W_1(q) / D(q)^4`` (the speed objective
``U^3 W_1 / D^4`` at ``U = 1``; discrete torque effort ``W_1`` and midpoint displacement ``D``
of :mod:`geoflap.optimize.transcription`), constraints ``G q_k <= h`` of the diamond at every node.

* SCP: :func:`geoflap.optimize.scp.optimize_stroke` (``max_iter=300``, ``continuous=False``:
  the bare discrete problem the peers solve, constraints at the nodes); its
  ``discrete_value`` is ``f``;
* SLSQP: ``scipy.optimize.minimize(method='SLSQP')`` with ``f`` and its exact gradient from
  :mod:`geoflap.optimize.transcription` (``grad W_1 = 2 J^T r``), the linear constraints with their
  constant
  Jacobian, ``ftol=1e-16``, ``maxiter=20000``. SLSQP minimises ``f / f(q_0)``: on the raw
  ``f`` (about 1e8 at the starts) its first QP fails ("Inequality constraints incompatible")
  from most starts. Its ``ftol`` is absolute on that scaled value; with ``ftol=1e-12`` it
  reported success after about 900 iterations at points that are not stationary (KKT
  residual 5e-3 to 0.8), so it is run to its own convergence;
* IPOPT: CasADi's ``nlpsol('ipopt')`` on an independent CasADi transcription
  (``experiments/_casadi_model.py``, from the SymPy blocks), ``tol=1e-10``, exact Hessians:
  CasADi's default (``IPOPT``, the reference of the goals) and, as a check on how much of
  IPOPT's time is CasADi's Hessian, the same exact Hessian assembled by the quotient rule from
  the sparse Hessians of ``W_1`` and ``D`` (``IPOPT-s``). Graphs and solvers are built once
  (build times reported); the timed region is the solve call only.

Before benchmarking, the CasADi ``f, W_1, D`` are checked against geoflap's at the starts and
at perturbed points (1e-10 relative); every final point is re-evaluated with geoflap's ``f``
so the values compare on one evaluator, and its first-order (KKT) residual is computed the
same way for all (``min_{y >= 0} |grad f + A^T y|_inf`` over the constraints with slack
below 1e-6, relative to the two terms of ``grad f``). "Same local minimum" is judged on the
value and on the distance of the nodes modulo the exact symmetries of the discrete problem
(cyclic relabelling of the nodes, time reversal, ``theta -> -theta``). BLAS runs
single-threaded (as inside the SCP). Times are the fastest of ``--repeat`` runs (wall
clock), the solvers' runs taken in turn so that a slow spell of the machine (its speed
drifts by 10-30 % over seconds) does not fall on one solver's repeats only.
Goals (issue): SCP reaches IPOPT's local minimum from the same start within 1e-6 relative, is
at least 10x faster than SLSQP and at least as fast as IPOPT. When a speed goal is missed,
one SCP run is profiled (cProfile).
"""

from __future__ import annotations

import argparse
import cProfile
import io
import math
import pstats
import time
from dataclasses import dataclass

import numpy as np
from _strokes import random_ellipses
from scipy.optimize import minimize, nnls
from threadpoolctl import threadpool_limits

from geoflap.admissible.region import diamond
from geoflap.optimize import transcription as discrete
from geoflap.optimize.options import Options
from geoflap.optimize.scp import Problem, optimize_stroke
from geoflap.stroke.stroke import Stroke

MODEL = "flapper4"
REL_GOAL = 1e-6
SOLVERS = ("SCP", "SLSQP", "IPOPT", "IPOPT-s")
#: the SCP on the bare discrete problem at fixed N (the peers solve that one)
SCP_OPTIONS = Options(max_iter=300, continuous=False)

# deterministic admissible ellipses (centre, radii, tilt), both directions; more starts than
# listed come from experiments/_strokes.random_ellipses (seeded)
STARTS = [
    ((0.4, 0.3), (0.6, 0.4), 0.0),
    ((-0.5, 1.0), (0.4, -0.3), 0.0),
    ((0.5, 0.6), (0.9, 0.6), 0.6),
    ((0.8, -0.6), (-0.5, 0.35), -0.4),
    ((-0.9, -0.3), (0.5, 0.5), 0.0),
    ((0.2, 1.2), (-0.7, 0.3), 1.0),
    ((1.2, 0.1), (0.3, 0.8), 0.3),
    ((-0.3, -1.1), (-0.6, 0.5), -0.8),
]


@dataclass
class Run:
    q: np.ndarray  # final nodes (N, 2)
    value: float  # the solver's own final objective
    iterations: int
    seconds: float  # wall time (best of the repeats)
    cpu: float  # process CPU time of that run
    status: str


def starts(count: int, nodes: int) -> list[tuple[str, np.ndarray]]:
    poly = diamond()
    out = []
    for c, r, tilt in STARTS:
        s = Stroke.ellipse(c, r, tilt, n=256).resampled(nodes)
        out.append((f"ellipse c=({c[0]:g}, {c[1]:g}) r=({r[0]:g}, {r[1]:g}) tilt={tilt:g}",
                     np.array(s.samples)))
    seed = 0
    while len(out) < count:
        q = Stroke(random_ellipses(1, 256, seed=seed)[0]).resampled(nodes).samples
        if np.all(poly.margin(q) > 0.05) and abs(discrete.displacement(MODEL, q)[0]) > 0.01:
            out.append((f"random_ellipses seed {seed}", np.array(q)))
        seed += 1
    for label, q in out[:count]:
        if np.any(poly.margin(q) <= 0) or abs(discrete.displacement(MODEL, q)[0]) < 1e-3:
            raise ValueError(f"start {label} is not strictly admissible or has D ~ 0")
    return out[:count]


def geoflap_f(q: np.ndarray) -> tuple[float, np.ndarray]:
    """``f = W_1 / D^4`` and its exact gradient (2N,), from geoflap.optimize.transcription."""
    res = discrete.torque_residuals(MODEL, q, 1.0)
    D, gD = discrete.displacement(MODEL, q)
    W = float(res.r @ res.r)
    gW = 2.0 * res.dense_jacobian().T @ res.r
    return W / D**4, gW / D**4 - 4.0 * W * gD / D**5


def check_same_problem(fun, qs: list[np.ndarray], rng: np.random.Generator) -> float:
    """Largest relative difference of CasADi's ``f, W_1, D`` to geoflap's at the starts and
    at random perturbations of them (kept inside the diamond)."""
    poly = diamond()
    worst = 0.0
    for q in qs:
        for trial in range(4):
            p = q if trial == 0 else q + 0.05 * rng.standard_normal(q.shape)
            if np.any(poly.violation(p) > 0):
                continue
            res = discrete.torque_residuals(MODEL, p, 1.0)
            D = discrete.displacement(MODEL, p)[0]
            W = float(res.r @ res.r)
            fc, Wc, Dc = (float(v) for v in fun(p.ravel()))
            for a, b in ((fc, W / D**4), (Wc, W), (Dc, D)):
                worst = max(worst, abs(a - b) / abs(b))
    return worst


def kkt_residual(q: np.ndarray, G: np.ndarray, h: np.ndarray, active_tol: float = 1e-6):
    """First-order residual ``min_{y >= 0} |grad f + A^T y|_inf`` over the constraints with
    slack ``<= active_tol``, relative to the size of the two terms of ``grad f = grad W_1 /
    D^4 - 4 W_1 grad D / D^5`` (which cancel at a free stationary point); and the number of
    those constraints."""
    n = q.shape[0]
    res = discrete.torque_residuals(MODEL, q, 1.0)
    D, gD = discrete.displacement(MODEL, q)
    W = float(res.r @ res.r)
    term_W = 2.0 * res.dense_jacobian().T @ res.r / D**4
    term_D = -4.0 * W * gD / D**5
    grad = term_W + term_D
    scale = max(float(np.max(np.abs(term_W))), float(np.max(np.abs(term_D))))
    slack = (h[None, :] - q @ G.T).ravel()  # (node, edge)
    rows = np.kron(np.eye(n), G)[slack <= active_tol]
    if rows.shape[0] == 0:
        return float(np.max(np.abs(grad))) / scale, 0
    y, _ = nnls(rows.T, -grad)
    return float(np.max(np.abs(grad + rows.T @ y))) / scale, rows.shape[0]


def match(a: np.ndarray, b: np.ndarray) -> tuple[float, str]:
    """``max |a - T b|`` minimised over the exact symmetries ``T`` of the discrete problem
    (``f`` is unchanged by them): cyclic relabelling of the nodes, time reversal and
    ``theta -> -theta``; with the minimising ``T`` named (``shift s``: ``b`` rolled by ``s``)."""
    best = (np.inf, "")
    for neg in (False, True):
        for rev in (False, True):
            c = (-b if neg else b)[::-1] if rev else (-b if neg else b)
            for k in range(b.shape[0]):
                d = float(np.max(np.abs(a - np.roll(c, k, axis=0))))
                if d < best[0]:
                    name = [f"shift {k}"] + (["reversed"] if rev else []) + (
                        ["-theta"] if neg else [])
                    best = (d, ", ".join(name))
    return best


def _timed(fn):
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - t0, time.process_time() - c0


def run_scp(q0: np.ndarray, nodes: int) -> Run:
    problem = Problem(objective="speed", cost="torque")
    r, t, c = _timed(lambda: optimize_stroke(problem, Stroke(q0), nodes=nodes,
                                             options=SCP_OPTIONS))
    return Run(np.array(r.stroke.samples), r.discrete_value, r.iterations, t, c,
               r.status.value)


def run_slsqp(q0: np.ndarray, G: np.ndarray, h: np.ndarray) -> Run:
    n = q0.shape[0]
    big_G = np.kron(np.eye(n), G)  # rows (node, edge), columns x = (q_0,1, q_0,2, ...)
    big_h = np.tile(h, n)
    cons = {"type": "ineq", "fun": lambda x: big_h - big_G @ x, "jac": lambda x: -big_G}
    scale = 1.0 / geoflap_f(q0)[0]

    def fun(x):
        f, g = geoflap_f(x.reshape(n, 2))
        return scale * f, scale * g

    r, t, c = _timed(lambda: minimize(fun, q0.ravel(), jac=True, method="SLSQP",
                                      constraints=[cons],
                                      options={"ftol": 1e-16, "maxiter": 20000}))
    return Run(r.x.reshape(n, 2), float(r.fun) / scale, int(r.nit), t, c, str(r.message))


def run_ipopt(solver, q0: np.ndarray, h: np.ndarray) -> Run:
    n = q0.shape[0]
    ubg = np.tile(h, n)
    sol, t, c = _timed(lambda: solver(x0=q0.ravel(), lbg=-np.inf, ubg=ubg))
    st = solver.stats()
    return Run(np.array(sol["x"]).reshape(n, 2), float(sol["f"]), int(st["iter_count"]), t,
               c, st["return_status"])


def interleaved(repeat: int, solvers: dict) -> dict[str, Run]:
    """Each solver's fastest of ``repeat`` runs, the runs taken in turn (SCP, SLSQP, IPOPT,
    ..., then again): this machine's speed drifts by 10-30 % over seconds (a virtual
    machine; wall and CPU time drift together), and consecutive repeats of one solver can
    all fall into a slow spell."""
    runs: dict[str, list[Run]] = {name: [] for name in solvers}
    for _ in range(repeat):
        for name, fn in solvers.items():
            runs[name].append(fn())
    return {name: min(rs, key=lambda r: r.seconds) for name, rs in runs.items()}


def profile_scp(q0: np.ndarray, nodes: int, top: int = 15) -> str:
    prof = cProfile.Profile()
    prof.enable()
    run_scp(q0, nodes)
    prof.disable()
    out = io.StringIO()
    stats = pstats.Stats(prof, stream=out).strip_dirs()
    stats.sort_stats("tottime").print_stats(top)
    stats.sort_stats("cumulative").print_stats(top)
    return out.getvalue()


def gmean(a) -> float:
    return math.exp(float(np.mean(np.log(a))))


def scaling(sizes: list[int], full_up_to: int) -> None:
    """Time per SCP iteration and per run against N (the bare discrete speed problem from
    the first listed start), with the fitted exponents between consecutive sizes. Runs
    above ``full_up_to`` nodes are cut at 8 iterations (per-iteration time only)."""
    c, r, tilt = STARTS[0]
    problem = Problem(objective="speed", cost="torque")
    print("SCP scaling: speed objective, torque cost, bare discrete problem, BLAS 1 thread")
    print(f"{'N':>5} {'iters':>6} {'run s':>9} {'per iter ms':>12} {'exp run':>8} "
          f"{'exp iter':>9}  status")
    prev = None
    for n in sizes:
        q0 = Stroke.ellipse(c, r, tilt, n=256).resampled(n).samples
        full = n <= full_up_to
        opts = Options(max_iter=300 if full else 8, continuous=False)
        res, t, _ = _timed(lambda q0=q0, opts=opts: optimize_stroke(problem, Stroke(q0),
                                                                     options=opts))
        per = t / max(res.iterations, 1)
        e_run = e_it = math.nan
        if prev is not None:
            pn, pt, pper, pfull = prev
            e_it = math.log(per / pper) / math.log(n / pn)
            if full and pfull:
                e_run = math.log(t / pt) / math.log(n / pn)
        print(f"{n:>5} {res.iterations:>6} {t if full else math.nan:>9.3f} {1e3 * per:>12.2f} "
              f"{e_run:>8.2f} {e_it:>9.2f}  {res.status.name}", flush=True)
        prev = (n, t, per, full)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--nodes", type=int, default=48,
                   help="time nodes (the default of geoflap optimize; the torque cost needs 48)")
    p.add_argument("--starts", type=int, default=4)
    p.add_argument("--repeat", type=int, default=5,
                   help="timed runs per solver, taken in turn (the fastest kept)")
    p.add_argument("--no-profile", action="store_true", help="never profile the SCP")
    p.add_argument("--scaling", type=int, nargs="*", default=None, metavar="N",
                   help="only the SCP's time per iteration and per run against N (default "
                        "24 48 96 192 384 768; full runs up to 384)")
    args = p.parse_args()
    if args.scaling is not None:
        with threadpool_limits(limits=1, user_api="blas"):
            scaling(args.scaling or [24, 48, 96, 192, 384, 768], 384)
        return
    try:
        import _casadi_model
    except ImportError as exc:  # casadi is an optional benchmark dependency
        raise SystemExit(f"{exc}: install the bench extra (pip install -e '.[bench]')") from exc

    n = args.nodes
    poly = diamond()
    G, h = poly.inequalities()
    cases = starts(args.starts, n)

    (fun, ipopt), t_build, _ = _timed(lambda: (_casadi_model.objective_function(n),
                                               _casadi_model.ipopt_solver(n, G)))
    ipopt_s, t_build_s, _ = _timed(lambda: _casadi_model.ipopt_solver(n, G,
                                                                      hessian="structured"))
    err = check_same_problem(fun, [q for _, q in cases], np.random.default_rng(1))
    print(f"discretised speed problem f = W_1/D^4: flapper4, paper parameters, N = {n} nodes, "
          f"diamond at every node")
    print(f"CasADi f, W_1, D vs transcription at {len(cases)} starts + perturbations: "
          f"max relative difference {err:.1e}")
    if err > 1e-10:
        raise SystemExit("the CasADi transcription is not the same problem (> 1e-10)")
    print(f"CasADi builds (SymPy -> graph -> nlpsol, once per N): IPOPT {t_build:.1f} s, "
          f"IPOPT-s {t_build_s:.1f} s")

    results = []
    with threadpool_limits(limits=1, user_api="blas"):
        run_scp(cases[0][1], n)  # warm-up (imports, first OSQP set-up)
        for _label, q0 in cases:
            results.append(interleaved(args.repeat, {
                "SCP": lambda q0=q0: run_scp(q0, n),
                "SLSQP": lambda q0=q0: run_slsqp(q0, G, h),
                "IPOPT": lambda q0=q0: run_ipopt(ipopt, q0, h),
                "IPOPT-s": lambda q0=q0: run_ipopt(ipopt_s, q0, h),
            }))

    print("\nfinal f = W_1/D^4 (re-evaluated by the transcription), relative to IPOPT's; max|dq|:"
          " distance (rad) of the SCP nodes to IPOPT's up to the problem's symmetries")
    print(f"{'#':>2} {'f SCP':>16} {'f SLSQP':>16} {'f IPOPT':>16} {'SCP/IP-1':>10} "
          f"{'SLSQP/IP-1':>11} {'IP-s/IP-1':>10} {'max|dq|':>9}  symmetry")
    rel = []
    for i, res in enumerate(results):
        f = {s: geoflap_f(res[s].q)[0] for s in SOLVERS}
        for s in SOLVERS:  # each solver's own value is the common evaluator's
            assert abs(res[s].value - f[s]) <= 1e-9 * f[s], (s, res[s].value, f[s])
        r = {s: f[s] / f["IPOPT"] - 1 for s in SOLVERS}
        dq, sym = match(res["SCP"].q, res["IPOPT"].q)
        print(f"{i:>2} {f['SCP']:>16.9f} {f['SLSQP']:>16.9f} {f['IPOPT']:>16.9f} "
              f"{r['SCP']:>10.1e} {r['SLSQP']:>11.1e} {r['IPOPT-s']:>10.1e} {dq:>9.1e}  "
              + (sym if dq < 1e-3 else "(different minimum)"))
        rel.append(r["SCP"])

    print("\nfirst-order residual (KKT, relative) / active constraints / max violation (rad)")
    print(f"{'#':>2}" + "".join(f" {s:>26}" for s in SOLVERS))
    for i, res in enumerate(results):
        cells = []
        for s in SOLVERS:
            k, m = kkt_residual(res[s].q, G, h)
            v = float(poly.violation(res[s].q).max())
            cells.append(f"{k:.1e} / {m:>2} / {v:.0e}")
        print(f"{i:>2}" + "".join(f" {c:>26}" for c in cells))

    print("\niterations and wall time (fastest of "
          f"{args.repeat}, taken in turn); ratios are time / SCP time")
    print(f"{'#':>2} {'iterations':>19}   {'SCP':>7} {'SLSQP':>7} {'IPOPT':>7} {'IPOPT-s':>7}"
          f" {'SLSQP/SCP':>10} {'IPOPT/SCP':>10} {'IP-s/SCP':>9}")
    ratios = {s: [] for s in SOLVERS[1:]}
    cpu_ratios = {s: [] for s in SOLVERS[1:]}
    for i, res in enumerate(results):
        its = "/".join(str(res[s].iterations) for s in SOLVERS)
        for s in SOLVERS[1:]:
            ratios[s].append(res[s].seconds / res["SCP"].seconds)
            cpu_ratios[s].append(res[s].cpu / res["SCP"].cpu)
        print(f"{i:>2} {its:>19}  " + "".join(f"{res[s].seconds:>7.3f}s" for s in SOLVERS)
              + f" {ratios['SLSQP'][-1]:>10.2f} {ratios['IPOPT'][-1]:>10.2f} "
              f"{ratios['IPOPT-s'][-1]:>9.2f}")
    print("   (iterations SCP/SLSQP/IPOPT/IPOPT-s)")

    print("\nstarts and exit states:")
    for i, ((label, _), res) in enumerate(zip(cases, results, strict=True)):
        print(f"{i:>2} {label}")
        print("     " + "; ".join(f"{s}: {res[s].status}" for s in SOLVERS))

    rel = np.abs(np.array(rel))
    r_sl, r_ip = np.array(ratios["SLSQP"]), np.array(ratios["IPOPT"])
    r_is = np.array(ratios["IPOPT-s"])
    same = rel <= REL_GOAL
    print("\nsummary vs the goals")
    print(f"  same local minimum as IPOPT (|f_SCP/f_IPOPT - 1| <= 1e-6): {int(same.sum())}/"
          f"{len(rel)} starts (per start: {', '.join(f'{x:.1e}' for x in rel)}) -> "
          f"{'met' if same.all() else 'MISSED'}")
    print(f"  >= 10x faster than SLSQP: SLSQP/SCP min {r_sl.min():.2f}, geometric mean "
          f"{gmean(r_sl):.2f} -> {'met' if r_sl.min() >= 10 else 'MISSED'}"
          + ("" if r_sl.min() >= 10 else f" (short by {10 / r_sl.min():.1f}x at worst, "
                                         f"{10 / gmean(r_sl):.1f}x on geometric mean)"))
    print(f"  at least as fast as IPOPT: IPOPT/SCP min {r_ip.min():.2f}, geometric mean "
          f"{gmean(r_ip):.2f} -> {'met' if r_ip.min() >= 1 else 'MISSED'}"
          + ("" if r_ip.min() >= 1 else f" (SCP {1 / r_ip.min():.1f}x slower at worst, "
                                        f"{1 / gmean(r_ip):.1f}x on geometric mean)"))
    print(f"  (IPOPT-s/SCP min {r_is.min():.2f}, geometric mean {gmean(r_is):.2f}; CPU-time "
          f"ratios, geometric means: SLSQP/SCP {gmean(cpu_ratios['SLSQP']):.2f}, IPOPT/SCP "
          f"{gmean(cpu_ratios['IPOPT']):.2f}, IPOPT-s/SCP {gmean(cpu_ratios['IPOPT-s']):.2f}; "
          f"builds not included)")
    if not args.no_profile and (r_sl.min() < 10 or r_ip.min() < 1):
        print(f"\ncProfile of one SCP run (start 0, N = {n}):")
        with threadpool_limits(limits=1, user_api="blas"):
            print(profile_scp(cases[0][1], n))


if __name__ == "__main__":
    main()
