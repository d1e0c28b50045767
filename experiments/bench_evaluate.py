"""Benchmark: delta = W/|D| for 10^4 strokes of 256 samples (flapper4, paper parameters).

    python experiments/bench_evaluate.py [--strokes 10000] [--workers 2]

Rows, measured in one run on the same strokes:
  * batched geoflap (one call for all strokes) on one thread, on ``--workers`` threads
    (``evaluate(..., workers=)``), and over ``--workers`` processes (the batch pickled to
    each in equal parts);
  * a plain per-stroke Python loop over the same function (on a subset, scaled);
  * the same batched algebra fed by ``sympy.lambdify`` of the unsimplified (expanded, not
    reduced) inertia blocks and their ``sympy.diff`` derivatives (on a subset, scaled).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
import types
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from _strokes import random_ellipses

from geoflap.dynamics.efficiency import evaluate
from geoflap.model.registry import GeneratedFrame, get_model


def batched(strokes: np.ndarray, model="flapper4", workers: int = 1) -> np.ndarray:
    """One vectorised call for the whole batch (evaluate blocks it internally)."""
    return evaluate(model, strokes, rotation=False, workers=workers).delta


def lambdified_model():
    """flapper4 whose forward frame is fed by sympy.lambdify of unsimplified expressions."""
    import sympy as sp

    from geoflap.model.derive.chain import THETA, inertia_blocks
    from geoflap.model.derive.specs import FLAPPER4

    loc, cpl, shp = inertia_blocks(FLAPPER4, "middle")
    link = FLAPPER4.links[0]
    args = (*THETA, link.J, link.m1, link.m2, link.l)

    def flat_function(arrays):
        """lambdify a list of sympy Arrays as one flat list, reshaped on return."""
        shapes = [a.shape for a in arrays]
        flat = [e for a in arrays for e in sp.flatten(a.tolist())]
        fn = sp.lambdify(args, flat, "numpy")

        def call(t1, t2, *p):
            shape = np.broadcast_shapes(np.shape(t1), np.shape(t2))
            vals = [np.broadcast_to(np.asarray(v, float), shape) for v in fn(t1, t2, *p)]
            out, k = [], 0
            for sh in shapes:
                size = int(np.prod(sh))
                out.append(np.stack(vals[k:k + size], axis=-1).reshape(shape + sh))
                k += size
            return tuple(out)

        return call

    blocks = [sp.Array(b.tolist()) for b in (loc, cpl, shp)]
    d1 = [sp.Array([b.diff(t).tolist() for t in THETA]) for b in (loc, cpl, shp)]
    inertia_blocks_fn = flat_function(blocks)
    inertia_blocks_d1_fn = flat_function(d1)

    m = get_model("flapper4")
    gen = m.frame("middle").module
    module = types.SimpleNamespace(inertia_blocks=inertia_blocks_fn,
                                   inertia_blocks_d1=inertia_blocks_d1_fn,
                                   POINTS=gen.POINTS, GROUP_ROWS=gen.GROUP_ROWS,
                                   N_LINKS=gen.N_LINKS)
    frame = GeneratedFrame("middle", gen.GROUP_ROWS, module, m.shape_names)
    return dataclasses.replace(m, name="flapper4-lambdify",
                               frames={"middle": frame}, default_frame="middle")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--strokes", type=int, default=10_000)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--loop-strokes", type=int, default=300)
    args = p.parse_args()
    strokes = random_ellipses(args.strokes)
    batched(strokes[:10])  # warm-up

    t0 = time.perf_counter()
    delta = batched(strokes)
    t_batch = time.perf_counter() - t0

    t0 = time.perf_counter()
    delta_thr = batched(strokes, workers=args.workers)
    t_thr = time.perf_counter() - t0
    assert np.array_equal(delta_thr, delta)

    parts = np.array_split(strokes, args.workers)
    with ProcessPoolExecutor(args.workers) as pool:
        list(pool.map(batched, [s[:10] for s in parts]))  # start the workers
        t0 = time.perf_counter()
        delta_par = np.concatenate(list(pool.map(batched, parts)))
        t_par = time.perf_counter() - t0
    assert np.allclose(delta_par, delta, rtol=1e-13)

    sub = strokes[: args.loop_strokes]
    t0 = time.perf_counter()
    delta_loop = np.array([float(evaluate("flapper4", s, rotation=False).delta) for s in sub])
    t_loop = (time.perf_counter() - t0) * args.strokes / len(sub)
    assert np.allclose(delta_loop, delta[: len(sub)], rtol=1e-12)

    lam = lambdified_model()
    t0 = time.perf_counter()
    delta_lam = batched(sub, lam)
    t_lam = (time.perf_counter() - t0) * args.strokes / len(sub)
    err_lam = np.max(np.abs(delta_lam - delta[: len(sub)]) / delta[: len(sub)])

    n = args.strokes
    print(f"delta for {n} strokes x {strokes.shape[1]} samples (flapper4, paper parameters)")
    print(f"{'method':<44}{'time (s)':>10}{'strokes/s':>12}{'ratio':>9}")
    rows = [("batched, 1 thread", t_batch), (f"batched, {args.workers} threads (workers=)", t_thr),
            (f"batched, {args.workers} processes (data pickled)", t_par),
            ("per-stroke Python loop (scaled)", t_loop),
            ("sympy.lambdify unsimplified, batched (scaled)", t_lam)]
    for name, t in rows:
        print(f"{name:<44}{t:>10.3f}{n / t:>12.0f}{t / t_thr:>9.1f}")
    e = evaluate("flapper4", strokes, rotation=False)
    refined = np.count_nonzero(e.points > strokes.shape[1])
    print(f"continuous integrals (rtol 1e-10): {refined} of {n} strokes needed more than their "
          f"{strokes.shape[1]} samples (at most {int(e.points.max())} points)")
    print(f"lambdify agrees with generated code to {err_lam:.1e} relative; "
          f"goal: >= 20,000 strokes/s on 2 cores")


if __name__ == "__main__":
    main()
