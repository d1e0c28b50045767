"""Optimal coordinates of chain3: convergence and time against the mesh, net-motion estimates
against stroke size in both frames, the BVI's error reduction, maps, metric stretch and
GeometricSystemPlotter's added-mass convention.

    python experiments/coordinates_chain3.py [--out results/coordinates] [--force]

Writes ``summary.json`` and PNG/PDF figures to ``--out``; a saved ``summary.json`` is reused
for the tables unless ``--force`` (the figures are redrawn from it where they can be).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from geoflap.coordinates import Box, ModelFrame, estimates, maps, optimal_coordinates
from geoflap.coordinates.adapter import GSPLinkParams
from geoflap.coordinates.frame_change import curvature
from geoflap.coordinates.stretch import metric_stretch
from geoflap.io import atomic_write
from geoflap.model.params import LinkParams
from geoflap.stroke.stroke import Stroke

BOX = Box.square(2.5)  # GeometricSystemPlotter's range for its three-link ideal swimmer


def circle(c, r, tilt=0.0, ratio=1.0, n=64):
    return Stroke.ellipse(np.asarray(c, float), np.array([r, ratio * r]), tilt, n=n).samples


def q1_fem_rotation(frame, box, nodes):
    """GeometricSystemPlotter's discretisation for comparison: bilinear (Q1) elements on a
    uniform ``nodes x nodes`` grid, 2x2 Gauss per element, natural boundary condition, the
    potential of the exact part of the rotational row, pinned to 0 at the centre node.
    Returns the grid axes and the nodal beta."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.linalg import spsolve

    t = [np.linspace(box.lo[k], box.hi[k], nodes) for k in range(2)]
    hx, hy = t[0][1] - t[0][0], t[1][1] - t[1][0]
    g = np.array([0.5 - 0.5 / np.sqrt(3), 0.5 + 0.5 / np.sqrt(3)])
    # reference element [0,1]^2, local nodes (0,0),(1,0),(0,1),(1,1)
    corners = [(0, 0), (1, 0), (0, 1), (1, 1)]
    rows, cols, vals = [], [], []
    rhs = np.zeros(nodes * nodes)
    ex, ey = np.meshgrid(np.arange(nodes - 1), np.arange(nodes - 1), indexing="ij")
    ex, ey = ex.ravel(), ey.ravel()
    for gu in g:
        for gv in g:
            w = 0.25 * hx * hy
            q = np.stack([t[0][ex] + gu * hx, t[1][ey] + gv * hy], axis=-1)
            a = frame.connection(q)[:, 2, :]  # (E, 2)
            grads = []
            for cx, cy in corners:
                dx = (1 if cx else -1) * (gv if cy else 1 - gv) / hx
                dy = (gu if cx else 1 - gu) * (1 if cy else -1) / hy
                grads.append((dx, dy))
            idx = [(ex + cx) * nodes + (ey + cy) for cx, cy in corners]
            for gi, ii in zip(grads, idx, strict=True):
                rhs += np.bincount(ii, w * (a[:, 0] * gi[0] + a[:, 1] * gi[1]),
                                   minlength=nodes * nodes)
                for gj, jj in zip(grads, idx, strict=True):
                    rows.append(ii)
                    cols.append(jj)
                    vals.append(np.full(len(ii), w * (gi[0] * gj[0] + gi[1] * gj[1])))
    K = coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                   shape=(nodes * nodes,) * 2).tocsr()
    pin = (nodes // 2) * nodes + nodes // 2
    keep = np.setdiff1d(np.arange(nodes * nodes), [pin])
    beta = np.zeros(nodes * nodes)
    beta[keep] = spsolve(K[keep][:, keep], rhs[keep])
    return t, beta.reshape(nodes, nodes)


def convergence(base, out):
    ref = optimal_coordinates(base, BOX, 44)
    t = np.linspace(-2.5, 2.5, 51)
    q = np.stack(np.meshgrid(t, t, indexing="ij"), axis=-1)
    h_ref = ref.change.group(q)
    rows = []
    for d in (4, 8, 12, 16, 20, 24, 28, 32, 36):
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            fr = optimal_coordinates(base, BOX, d)
            times.append(time.perf_counter() - t0)
        err = np.abs(fr.change.group(q) - h_ref).max(axis=(0, 1))
        rows.append({"degree": d, "unknowns": fr.change.basis.size - 1,
                     "points": fr.info["points"] ** 2, "seconds": min(times),
                     "error_x": err[0], "error_y": err[1], "error_beta": err[2],
                     "norm_after": fr.info["norm_after"]})
        print(f"degree {d:3d}: {min(times):6.2f} s, max error of h (x, y, beta) "
              f"{err[0]:.2e} {err[1]:.2e} {err[2]:.2e}")
    fem = []
    beta_ref = ref.change.evaluate
    for nodes in (11, 21, 31, 61, 121):
        t0 = time.perf_counter()
        axes, beta = q1_fem_rotation(base, BOX, nodes)
        dt = time.perf_counter() - t0
        qq = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
        err = np.abs(beta - beta_ref(qq, order=0)["beta"]).max()
        fem.append({"nodes": nodes, "seconds": dt, "error_beta": float(err)})
        print(f"Q1 FEM {nodes:3d}x{nodes:<3d}: {dt:6.2f} s, max error of beta {err:.2e}")
    fo = np.polyfit(np.log([1 / (f["nodes"] - 1) for f in fem]),
                    np.log([f["error_beta"] for f in fem]), 1)[0]
    rate = -np.polyfit([r["degree"] for r in rows], np.log([r["error_beta"] for r in rows]),
                       1)[0]
    print(f"spectral: error ~ exp(-{rate:.3f} degree); Q1 FEM: error ~ h^{fo:.2f}")
    return {"spectral": rows, "spectral_rate": rate, "q1_fem": fem, "q1_fem_order": fo,
            "reference_degree": 44, "ref_info": ref.info}


def estimate_orders(base, opt):
    radii = np.geomspace(0.05, 1.2, 9)
    out = {}
    for centre in ((0.0, 0.0), (0.8, -0.6)):
        key = f"{centre[0]:g},{centre[1]:g}"
        out[key] = {"radii": radii.tolist()}
        for fr in (base, opt):
            errs = {"bvi": [], "cbvi": [], "second_order": []}
            for r in radii:
                e = estimates(fr, circle(centre, r, 0.4, 0.7)).errors()
                for k in errs:
                    errs[k].append(float(np.hypot(*e[k])))
            small = slice(0, 5)
            orders = {k: float(np.polyfit(np.log(radii[small]), np.log(np.array(v)[small]),
                                          1)[0]) for k, v in errs.items()}
            out[key][fr.name] = {"errors": errs, "orders": orders}
            print(f"centre {key}, {fr.name:>7} frame: fitted orders " +
                  ", ".join(f"{k} {v:.2f}" for k, v in orders.items()))
    return out


def reduction(base, opt, count=40):
    rng = np.random.default_rng(2026)
    ratios = {"bvi": [], "cbvi": [], "second_order": []}
    worse = 0
    for _ in range(count):
        c = rng.uniform(-1.6, 1.6, 2)
        r = rng.uniform(0.1, 0.8)
        s = circle(c, r, rng.uniform(0, np.pi), rng.uniform(0.3, 1.0))
        eb, eo = estimates(base, s).errors(), estimates(opt, s).errors()
        for k in ratios:
            ratios[k].append(float(np.hypot(*eo[k]) / np.hypot(*eb[k])))
        worse += ratios["bvi"][-1] > 1
    summary = {k: {"median": float(np.median(v)), "geometric_mean":
                   float(np.exp(np.mean(np.log(v)))), "max": float(np.max(v))}
               for k, v in ratios.items()}
    summary["bvi_worse_count"] = int(worse)
    summary["count"] = count
    print(f"error ratio optimal / original over {count} random ellipses: " + ", ".join(
        f"{k} median {v['median']:.3f} (max {v['max']:.3f})" for k, v in summary.items()
        if isinstance(v, dict)) + f"; BVI worse in {worse}")
    return summary


def gsp_convention():
    """GeometricSystemPlotter's sysf_three_link_HighRe: links of length 1 (a = 0.5), b/a = 0.1,
    unit fluid and solid density, joints at the tips; geoflap's Newman rotational added
    inertia against its rho_f (a^2 - b^2)^2."""
    res = {}
    box = Box.square(2.5)
    s = circle((0.0, 0.0), 1.0)  # a circle of radius 1 about the straight shape
    for name, params in (("geoflap", LinkParams(a=0.5)), ("gsp", GSPLinkParams(a=0.5))):
        base = ModelFrame.of("chain3", params=params)
        opt = optimal_coordinates(base, box)
        t = np.linspace(-2.5, 2.5, 101)
        q = np.stack(np.meshgrid(t, t, indexing="ij"), axis=-1)
        F = curvature(base, q)
        Fo = curvature(opt, q)
        eb, eo = estimates(base, s), estimates(opt, s)
        res[name] = {"J": params.inertia[0], "max_abs_F": np.abs(F).max(axis=(0, 1)).tolist(),
                     "max_abs_F_optimal": np.abs(Fo).max(axis=(0, 1)).tolist(),
                     "circle_r1": eb.as_dict(), "circle_r1_optimal": eo.as_dict(),
                     "beta_h_range": float(np.ptp(opt.change.group(q)[..., 2])),
                     "norm_before": opt.info["norm_before"], "norm_after": opt.info["norm_after"]}
        print(f"{name:>8}: J = {params.inertia[0]:.5f}; circle r=1 exact {eb.as_dict()['exact']}; "
              f"cBVI (optimal) {eo.as_dict()['cbvi']}")
    return res


def figures(base, opt, summary, out):
    shape = ("alpha1", "alpha2")
    gaits = [circle((0, 0), 1.0), circle((0.8, -0.6), 0.6, 0.4, 0.7)]
    maps.save(maps.curvature_rows([base, opt], BOX, "total", shape_names=shape, strokes=gaits),
              out / "chain3_constraint_curvature")
    maps.save(maps.curvature_rows([base, opt], BOX, "exterior", shape_names=shape,
                                  strokes=gaits), out / "chain3_exterior_curvature")
    maps.save(maps.connection_fields([base, opt], BOX, shape_names=shape),
              out / "chain3_connection_fields")
    maps.save(maps.frame_change_map(opt, shape_names=shape), out / "chain3_frame_change")
    st = metric_stretch(base.metric, BOX, n=41)
    summary["stretch"] = {"n": 41, **st.distortion(), "evaluations": st.iterations}
    print(f"metric stretch 41x41 over the box: edge-length error {st.distortion()}")
    maps.save(maps.stretch_map(st, opt, 0, gaits), out / "chain3_stretch")
    for key, data in summary["orders"].items():
        radii = np.array(data["radii"])
        errs = {fr: data[fr]["errors"] for fr in ("middle", "optimal")}
        orders = {fr: data[fr]["orders"] for fr in ("middle", "optimal")}
        maps.save(maps.estimate_errors(radii, errs, orders,
                                       f"chain3: circles (aspect 0.7) about ({key})"),
                  out / f"chain3_estimate_errors_{key.replace(',', '_').replace('.', 'p')}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("results/coordinates"))
    p.add_argument("--force", action="store_true")
    args = p.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "summary.json"
    base = ModelFrame.of("chain3")
    t0 = time.perf_counter()
    opt = optimal_coordinates(base, BOX)
    print(f"optimal coordinates, chain3, {BOX.describe()}, degree {opt.info['degree']}: "
          f"{time.perf_counter() - t0:.2f} s (machine shared; see the table for repeats)")
    if path.exists() and not args.force:
        summary = json.loads(path.read_text())
        print(f"reusing {path} (--force recomputes)")
    else:
        summary = {"optimal_info": opt.info, "convergence": convergence(base, args.out),
                   "orders": estimate_orders(base, opt), "reduction": reduction(base, opt),
                   "gsp": gsp_convention()}
    figures(base, opt, summary, args.out)
    atomic_write(path, json.dumps(summary, indent=1))
    print(f"wrote {path} and figures in {args.out}")


if __name__ == "__main__":
    main()
