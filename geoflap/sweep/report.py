"""``geoflap sweep report DIR``: figures and a written report of a finished sweep.

* ``values.png``: every objective's value against every swept parameter (one panel each;
  hollow markers: strokes that collide; the star: Ross's flapper);
* ``pareto.png``: designs in the plane of two objectives (the first two optimised ones, or
  the small-stroke infimum and the first optimised one), the non-dominated designs joined;
* ``strokes.png``: the optimal strokes of the best designs (and Ross's) side by side in shape
  space, inside the polygon the optimiser worked in;
* ``report.md``: the best flapper found for the ranking objective, by how much it beats
  Ross's, how its stroke differs, the best design per objective and any failures.
"""

from __future__ import annotations

import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from geoflap.io import atomic_write
from geoflap.sweep import evaluate_design as adapter
from geoflap.sweep.execute import ROSS, best_row, primary_objective
from geoflap.sweep.table import read_table

__all__ = ["pareto_front", "write_report"]

_LABEL = {"smallstroke": "small-stroke infimum", "smallstroke_free":
          "small-stroke infimum, collision-free", "speed": "effort per distance at speed U",
          "distance": "least cost for D = D0", "bound": "certified lower bound on E/D"}


def pareto_front(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated points (both coordinates minimised), by increasing x."""
    order = np.lexsort((y, x))
    front, best = [], math.inf
    for i in order:
        if y[i] < best:
            front.append(int(i))
            best = y[i]
    return np.array(front, dtype=int)


def _save(fig, path: Path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=130)
    atomic_write(path, buf.getvalue())


def _ok(rows: list[dict], objective: str, cost: str) -> list[dict]:
    return [r for r in rows if r["objective"] == objective and r["cost"] == cost
            and r["status"] != "failed" and r["value"] is not None]


def _is_ross(row: dict, parameters: list[str]) -> bool:
    return all(abs(row[p] - ROSS[p]) <= 1e-12 for p in parameters)


def _pairs(rows: list[dict]) -> list[tuple[str, str]]:
    seen: list[tuple[str, str]] = []
    for r in rows:
        key = (r["objective"], r["cost"])
        if key not in seen:
            seen.append(key)
    return seen


def _values_figure(rows, parameters, pairs, path: Path) -> None:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(pairs), len(parameters), squeeze=False,
                             figsize=(3.6 * len(parameters), 2.8 * len(pairs)),
                             constrained_layout=True)
    for i, (obj, cost) in enumerate(pairs):
        ok = _ok(rows, obj, cost)
        v = np.array([r["value"] for r in ok])
        for j, p in enumerate(parameters):
            ax = axes[i, j]
            x = np.array([r[p] for r in ok])
            free = np.array([r["collision_free"] is not False for r in ok], dtype=bool)
            ax.scatter(x[free], v[free], s=14, c="C0")
            ax.scatter(x[~free], v[~free], s=14, facecolors="none", edgecolors="C0")
            ross = [r for r in ok if _is_ross(r, parameters)]
            if ross:
                ax.scatter([ross[0][p]], [ross[0]["value"]], marker="*", s=120, c="C3",
                           zorder=3, label="Ross")
            if v.size and v.min() > 0 and v.max() > 10 * v.min():
                ax.set_yscale("log")
            ax.set_xlabel(p)
            if j == 0:
                ax.set_ylabel(f"{obj} ({cost})")
    fig.suptitle("value against each swept parameter (hollow: the stroke collides)")
    _save(fig, path)
    plt.close(fig)


def _pareto_pair(pairs: list[tuple[str, str]]) -> tuple[tuple[str, str], tuple[str, str]] | None:
    optimised = [p for p in pairs if p[0] in ("speed", "distance")]
    small = [p for p in pairs if p[0].startswith("smallstroke")]
    if len(optimised) >= 2:
        return optimised[1], optimised[0]
    if optimised and small:
        return small[-1], optimised[0]
    return (pairs[0], pairs[1]) if len(pairs) >= 2 else None


def _pareto_figure(rows, parameters, pair, path: Path) -> list[dict]:
    import matplotlib.pyplot as plt

    (ox, cx), (oy, cy) = pair
    by_design: dict[str, dict[str, Any]] = {}
    for r in _ok(rows, ox, cx):
        by_design.setdefault(r["design"], {})["x"] = r
    for r in _ok(rows, oy, cy):
        by_design.setdefault(r["design"], {})["y"] = r
    both = [d for d in by_design.values() if "x" in d and "y" in d]
    fig, ax = plt.subplots(figsize=(5.6, 4.4), constrained_layout=True)
    front_rows: list[dict] = []
    if both:
        x = np.array([d["x"]["value"] for d in both])
        y = np.array([d["y"]["value"] for d in both])
        ax.scatter(x, y, s=14, c="0.6", label="designs")
        front = pareto_front(x, y)
        ax.plot(x[front], y[front], "o-", c="C1", ms=5, label="Pareto front")
        front_rows = [both[i]["y"] for i in front]
        ross = [d for d in both if _is_ross(d["x"], parameters)]
        if ross:
            ax.scatter([ross[0]["x"]["value"]], [ross[0]["y"]["value"]], marker="*", s=140,
                       c="C3", zorder=3, label="Ross")
        ax.legend(fontsize=8)
        for values, scale in ((x, ax.set_xscale), (y, ax.set_yscale)):
            if values.min() > 0 and values.max() > 10 * values.min():
                scale("log")
    ax.set_xlabel(f"{_LABEL.get(ox, ox)} ({cx})")
    ax.set_ylabel(f"{_LABEL.get(oy, oy)} ({cy})")
    ax.set_title("Pareto front (both minimised)")
    _save(fig, path)
    plt.close(fig)
    return front_rows


def _strokes_figure(folder: Path, best: list[dict], ross: dict | None, parameters, polygon: str,
                    path: Path) -> None:
    import matplotlib.pyplot as plt

    shown = best + ([ross] if ross is not None and ross not in best else [])
    shown = [r for r in shown if r.get("stroke_file")]
    if not shown:
        return
    fig, axes = plt.subplots(1, len(shown), squeeze=False, figsize=(3.2 * len(shown), 3.4),
                             constrained_layout=True)
    outer = adapter.polygon_vertices(polygon)
    for ax, r in zip(axes[0], shown, strict=True):
        s = adapter.load_stroke(folder / r["stroke_file"]).resampled(256).samples
        v = np.vstack([outer, outer[:1]])
        ax.plot(v[:, 0], v[:, 1], c="0.7", lw=0.8)
        loop = np.vstack([s, s[:1]])
        ax.plot(loop[:, 0], loop[:, 1], c="C3" if r is ross else "C0")
        ax.annotate("", xy=s[8], xytext=s[0], arrowprops={"arrowstyle": "->", "lw": 1.2})
        ax.set_aspect("equal")
        ax.set_xlabel("theta1")
        ax.set_ylabel("theta2")
        label = ", ".join(f"{p}={r[p]:.3g}" for p in parameters)
        ax.set_title(("Ross: " if r is ross else "") + f"{label}\n{r['value']:.5g}", fontsize=8)
    fig.suptitle(f"optimal strokes ({best[0]['objective']}, {best[0]['cost']})")
    _save(fig, path)
    plt.close(fig)


def _stroke_summary(folder: Path, row: dict) -> dict[str, float]:
    s = adapter.load_stroke(folder / row["stroke_file"])
    fine = s.resampled(512).samples
    return {"T": s.period, "ptp1": float(np.ptp(fine[:, 0])), "ptp2": float(np.ptp(fine[:, 1])),
            "c1": float(fine[:, 0].mean()), "c2": float(fine[:, 1].mean())}


def _unit_extra(folder: Path, row: dict) -> dict[str, Any]:
    key = f"d{row['design']}-{_unit_objective(row['objective'])}-{row['cost']}"
    path = folder / "units" / f"{key}.json"
    if not path.exists():
        return {}
    data = json.loads(path.read_text(encoding="utf-8"))
    return next((r for r in data["rows"] if r["objective"] == row["objective"]), {})


def _unit_objective(row_objective: str) -> str:
    return "smallstroke" if row_objective.startswith("smallstroke") else row_objective


def _fmt(row: dict, parameters) -> str:
    return ", ".join(f"{p} = {row[p]:.6g}" for p in parameters)


def write_report(folder: str | Path) -> Path:
    """Draw the figures and write ``report.md`` for the sweep in ``folder``; its path."""
    import matplotlib

    matplotlib.use("Agg")
    folder = Path(folder)
    spec = json.loads((folder / "spec.json").read_text(encoding="utf-8"))
    rows = read_table(folder / "results.csv")
    if not rows:
        raise ValueError(f"{str(folder / 'results.csv')!r} has no rows yet")
    parameters = [a["name"] for a in spec["axes"]]
    admissible = spec["settings"]["admissible"]
    pairs = _pairs(rows)
    primary = primary_objective(tuple(spec["objectives"]), admissible)
    cost = "energy" if primary == "bound" else spec["costs"][0]
    _values_figure(rows, parameters, pairs, folder / "values.png")
    pair = _pareto_pair(pairs)
    front = _pareto_figure(rows, parameters, pair, folder / "pareto.png") if pair else []

    strict = admissible == "collision-free" and primary in ("speed", "distance")
    ranked = sorted((r for r in _ok(rows, primary, cost)
                     if not (strict and r["collision_free"] is False)),
                    key=lambda r: r["value"])
    best = ranked[0] if ranked else None
    ross_rows = [r for r in _ok(rows, primary, cost) if _is_ross(r, parameters)]
    ross = ross_rows[0] if ross_rows else None
    if best is not None and best.get("stroke_file"):
        _strokes_figure(folder, ranked[:4], ross, parameters, spec["settings"]["polygon"],
                        folder / "strokes.png")

    designs = len({r["design"] for r in rows})
    lines = [f"# Sweep report: {spec['model']}, {designs} designs", "",
             f"Swept: {', '.join(parameters)}; fixed: "
             f"{', '.join(f'{k} = {v:g}' for k, v in spec['fixed'].items()) or 'none'} "
             f"(others at Ross's values). Objectives: {', '.join(spec['objectives'])}; costs: "
             f"{', '.join(spec['costs'])}; admissible: {admissible} in the polygon "
             f"{spec['settings']['polygon']!r}; seed {spec['settings']['seed']}.", "",
             f"Ranking objective: **{primary}** ({cost}), {_LABEL.get(primary, primary)}; lower "
             f"is better" + (" (collision-free strokes only)" if strict else "") + ".", ""]
    lines.append("## Best flapper")
    if best is None:
        lines.append("No design finished the ranking objective.")
    else:
        lines.append(f"**{_fmt(best, parameters)}** (design {best['design']}): value "
                     f"{best['value']:.8g}, status {best['status']}.")
        if ross is not None:
            gain = (ross["value"] - best["value"]) / ross["value"]
            verdict = (f"beats it by {100 * gain:.1f} % (Ross / best = "
                       f"{ross['value'] / best['value']:.3f})" if gain > 0 else
                       "is Ross's flapper itself" if best is ross else
                       f"does not beat it ({-100 * gain:.1f} % higher)")
            free = {True: "collision-free", False: "colliding", None: "collisions not tested"}
            lines.append(f"Ross's flapper ({_fmt(ross, parameters)}): {ross['value']:.8g} "
                         f"({free[ross['collision_free']]}); the best design {verdict}.")
        if best.get("stroke_file") and ross is not None and ross.get("stroke_file"):
            b, o = _stroke_summary(folder, best), _stroke_summary(folder, ross)
            eb, eo = _unit_extra(folder, best), _unit_extra(folder, ross)
            mine = adapter.load_stroke(folder / best["stroke_file"]).samples
            theirs = adapter.load_stroke(folder / ross["stroke_file"]).samples
            # the nearest image of Ross's loop under the flapper's symmetries (run backwards,
            # reflected theta -> -theta), so that a mere mirror image does not count as a change
            dist = min(adapter.loop_distance(mine, image) for image in
                       (theirs, theirs[::-1], -theirs, -theirs[::-1]))
            lines += ["", "How the strokes differ (best / Ross):", "",
                      "| | best | Ross |", "|---|---|---|",
                      f"| period T | {b['T']:.4g} | {o['T']:.4g} |",
                      f"| distance per stroke abs(D) | {abs(eb.get('D', math.nan)):.4g} | "
                      f"{abs(eo.get('D', math.nan)):.4g} |",
                      f"| effort W | {eb.get('W', math.nan):.4g} | {eo.get('W', math.nan):.4g} |",
                      f"| theta1 range (rad) | {b['ptp1']:.3f} | {o['ptp1']:.3f} |",
                      f"| theta2 range (rad) | {b['ptp2']:.3f} | {o['ptp2']:.3f} |",
                      f"| centre (rad) | ({b['c1']:.3f}, {b['c2']:.3f}) | "
                      f"({o['c1']:.3f}, {o['c2']:.3f}) |", "",
                      f"RMS distance between the two loops (best time shift, nearest mirror "
                      f"image or reversal of Ross's): {dist:.3f} rad."]
            d_ratio = abs(eb.get("D", math.nan)) / abs(eo.get("D", math.nan))
            w_ratio = eb.get("W", math.nan) / eo.get("W", math.nan)
            lines += ["", f"At the same mean speed the best design swims {d_ratio:.3g} times as "
                      f"far per stroke (so its stroke lasts {d_ratio:.3g} times as long) for "
                      f"{w_ratio:.3g} times the effort per stroke; its loop spans "
                      f"{b['ptp1'] / o['ptp1']:.3g} and {b['ptp2'] / o['ptp2']:.3g} times "
                      f"Ross's ranges of theta1 and theta2."]
    lines += ["", "## Best design per objective", "",
              "| objective | cost | best value | design | Ross's value |", "|---|---|---|---|---|"]
    for obj, c in pairs:
        b = best_row(rows, obj, c, admissible)
        r = [x for x in _ok(rows, obj, c) if _is_ross(x, parameters)]
        lines.append(f"| {obj} | {c} | {b['value']:.6g} | {_fmt(b, parameters)} | "
                     f"{r[0]['value']:.6g} |" if b is not None and r else
                     f"| {obj} | {c} | {b['value']:.6g} | {_fmt(b, parameters)} | - |"
                     if b is not None else f"| {obj} | {c} | - | - | - |")
    if front:
        lines += ["", f"Pareto front ({pair[0][0]} vs {pair[1][0]}): "
                  + "; ".join(_fmt(r, parameters) for r in front) + "."]
    failed = [r for r in rows if r["status"] == "failed"]
    colliding = [r for r in rows if r["collision_free"] is False
                 and r["objective"] in ("speed", "distance")]
    lines += ["", "## Failures and caveats", ""]
    lines.append(f"{len(failed)} failed rows." if failed else "No failed rows.")
    for r in failed[:20]:
        lines.append(f"- design {r['design']} ({_fmt(r, parameters)}), {r['objective']}: "
                     f"{r['error']}")
    if colliding:
        lines.append(f"{len(colliding)} optimised strokes collide (exact ellipse test on the "
                     f"interpolant); they are not ranked when admissible is collision-free.")
    lines += ["", "Figures: values.png, pareto.png, strokes.png.", ""]
    path = folder / "report.md"
    atomic_write(path, "\n".join(lines))
    return path
