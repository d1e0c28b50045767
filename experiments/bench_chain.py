"""Benchmark: derivation on demand of chains of 3 to 7 links, and the cost of evaluating them.

    python experiments/bench_chain.py [--links 3,4,5,7] [--strokes 200]

* derivation: :func:`geoflap.model.derive.fourier.module_text` for a chain of ``N`` links in
  the middle link's frame and in a joint frame, in a fresh cache (SymPy included, no import
  time), and the time of a second use (the module read from the cache);
* throughput: net motion (Lie-group integrator), torque effort ``W`` and energy ``E`` of
  random smooth strokes of 256 samples, strokes per second, for every chain and for the
  shipped flapper (``evaluate``, its abelian fast path, and the same quantities by the
  general path in its SE(2) frame).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

import numpy as np


def strokes(n_shape: int, count: int, samples: int = 256, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.arange(samples) / samples
    c, u, v = 0.4 * rng.standard_normal((3, count, 1, n_shape))
    return c + u * np.cos(2 * np.pi * t)[:, None] + v * np.sin(2 * np.pi * t)[:, None]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--links", default="3,4,5,7")
    p.add_argument("--strokes", type=int, default=200)
    args = p.parse_args()
    os.environ["GEOFLAP_CACHE"] = tempfile.mkdtemp(prefix="geoflap-bench-")
    import sympy  # noqa: F401  (import time is not derivation time)

    from geoflap.dynamics.displacement import net_motion
    from geoflap.dynamics.efficiency import evaluate
    from geoflap.dynamics.torque import energy_cost, torque_effort
    from geoflap.model import ChainSpec, Link, model_from_spec
    from geoflap.model import chain as chain_module

    print(f"{'links':>5} {'frame':>8} {'derive (s)':>11} {'2nd use (s)':>12} "
          f"{'frequencies':>12} {'module (kB)':>12}")
    models = []
    for n in (int(x) for x in args.links.split(",")):
        for frame in (f"link:{(n + 1) // 2}", f"joint:{n // 2}"):
            chain_module._load.cache_clear()
            t0 = time.perf_counter()
            mod = chain_module.derived_module(n, frame)
            first = time.perf_counter() - t0
            chain_module._load.cache_clear()
            t0 = time.perf_counter()
            chain_module.derived_module(n, frame)
            second = time.perf_counter() - t0
            size = os.path.getsize(mod.__file__) / 1e3
            print(f"{n:>5} {frame:>8} {first:>11.2f} {second:>12.4f} "
                  f"{mod.FREQUENCIES.shape[0]:>12} {size:>12.1f}")
        links = tuple(Link(1.0 - 0.05 * i, 0.1, 0.02 * i, 1.0 + 0.1 * i) for i in range(n))
        models.append(model_from_spec(ChainSpec(name=f"bench{n}", links=links,
                                                frame=f"link:{(n + 1) // 2}")))

    print(f"\nnet motion + W + E, {args.strokes} strokes x 256 samples")
    print(f"{'model':<34}{'strokes/s':>12}")
    for m in models:
        batch = strokes(m.n_shape, args.strokes)
        t0 = time.perf_counter()
        net_motion(m, batch)
        torque_effort(m, batch)
        energy_cost(m, batch)
        dt = time.perf_counter() - t0
        print(f"{m.name + f' ({m.n_shape}-D shape)':<34}{args.strokes / dt:>12.0f}")
    batch = strokes(2, args.strokes)
    t0 = time.perf_counter()
    evaluate("flapper4", batch, rotation=False)
    dt = time.perf_counter() - t0
    print(f"{'flapper4 evaluate (abelian path)':<34}{args.strokes / dt:>12.0f}")
    t0 = time.perf_counter()
    net_motion("flapper4", batch, frame="middle-se2")
    torque_effort("flapper4", batch)
    energy_cost("flapper4", batch)
    dt = time.perf_counter() - t0
    print(f"{'flapper4 SE(2) frame, same path':<34}{args.strokes / dt:>12.0f}")
    print("\n(the machine is shared: compare the rows with each other, not across runs)")


if __name__ == "__main__":
    main()
