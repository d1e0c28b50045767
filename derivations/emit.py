"""Emit plain, vectorised NumPy modules from the symbolic models (run by ``geoflap derive``).

Each model frame becomes ``geoflap/_generated/<model>_<frame>.py`` with:

* ``inertia_blocks(theta1, theta2, J, m1, m2, l) -> (I_loc, I_cpl, I_shp)`` with shapes
  ``(..., k, k)``, ``(..., k, 2)``, ``(..., 2, 2)`` (``k`` group rows of the frame);
* ``inertia_blocks_d1`` -> the same with an axis ``(..., 2, ...)`` for ``d/dtheta_j``;
* ``inertia_blocks_d2`` -> with two axes ``(..., 2, 2, ...)`` for ``d2/dtheta_i dtheta_j``;
* ``link_poses(theta1, theta2, l) -> (..., N, 3)``: ``(phi, x, y)`` of each link in the frame;
* ``point_<name>(theta1, theta2, l) -> (..., 2)`` for the model's named points;
* for abelian frames (one group row) the closed forms ``connection`` ``(..., 1, 2)``,
  ``exterior_derivative`` ``(..., 1)`` and ``reduced_metric`` ``(..., 2, 2)``.

All derivatives are symbolic. Output is deterministic: inputs are built in a fixed order and
``sympy.cse`` runs with canonical ordering, so regeneration is byte-identical.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import sympy as sp
from chain import THETA, ModelSpec, inertia_blocks, link_placements, point_in_frame
from sympy.printing.numpy import NumPyPrinter

HERE = Path(__file__).resolve().parent
PRINTER = NumPyPrinter({"fully_qualified_modules": True, "allow_unknown_functions": False})


def source_hash() -> str:
    """sha256 of every derivation script, in name order."""
    h = hashlib.sha256()
    for path in sorted(HERE.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def _print(expr: sp.Expr) -> str:
    return PRINTER.doprint(expr).replace("numpy.", "np.")


def _function(
    name: str,
    args: tuple[sp.Symbol, ...],
    outputs: list[tuple[str, sp.Matrix | sp.Array, tuple[int, ...]]],
    doc: str,
) -> str:
    """One vectorised function returning arrays whose trailing axes are ``shape``."""
    flat: list[sp.Expr] = []
    for out_name, mat, shape in outputs:
        arr = sp.Array(mat.tolist() if isinstance(mat, sp.MatrixBase) else mat)
        if arr.shape != shape:
            raise ValueError(f"{out_name}: shape {arr.shape} != {shape}")
        flat.extend(sp.flatten(arr.tolist()))
    subs, reduced = sp.cse(flat, symbols=sp.numbered_symbols("x"), order="canonical")
    arg_names = ", ".join(str(a) for a in args)
    lines = [f"def {name}({arg_names}):", f'    """{doc}"""']
    lines.append(f"    {arg_names}, = _as_arrays({arg_names})")
    lines.append(f"    _shape = np.broadcast_shapes({', '.join(f'{a}.shape' for a in args)})")
    for sym, expr in subs:
        lines.append(f"    {sym} = {_print(expr)}")
    k = 0
    names = []
    for out_name, _, shape in outputs:
        lines.append(f"    {out_name} = np.empty(_shape + {shape!r})")
        count = 1
        for s in shape:
            count *= s
        for flat_index in range(count):
            idx = []
            rest = flat_index
            for s in reversed(shape):
                idx.append(rest % s)
                rest //= s
            idx = ", ".join(str(i) for i in reversed(idx))
            lines.append(f"    {out_name}[..., {idx}] = {_print(reduced[k])}")
            k += 1
        names.append(out_name)
    lines.append(f"    return {', '.join(names)}")
    return "\n".join(lines) + "\n"


def _derivative(mat: sp.Matrix, order: int) -> sp.Array:
    if order == 1:
        return sp.Array([mat.diff(th).tolist() for th in THETA])
    return sp.Array([[mat.diff(a).diff(b).tolist() for b in THETA] for a in THETA])


def module_text(spec: ModelSpec, frame: str) -> str:
    """Source text of the generated module for one model frame."""
    loc, cpl, shp = inertia_blocks(spec, frame)
    k = loc.shape[0]
    link = spec.links[0]
    params = (link.J, link.m1, link.m2, link.l)
    args = (*THETA, *params)
    n = len(spec.links)
    doc_args = "Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."
    parts = [
        _function(
            "inertia_blocks",
            args,
            [("I_loc", loc, (k, k)), ("I_cpl", cpl, (k, 2)), ("I_shp", shp, (2, 2))],
            f"Locked inertia (...,{k},{k}), coupling (...,{k},2), shape inertia (...,2,2). "
            + doc_args,
        ),
        _function(
            "inertia_blocks_d1",
            args,
            [
                ("dI_loc", _derivative(loc, 1), (2, k, k)),
                ("dI_cpl", _derivative(cpl, 1), (2, k, 2)),
                ("dI_shp", _derivative(shp, 1), (2, 2, 2)),
            ],
            "First derivatives; axis -3 (or -3 of each block) is d/dtheta_j. " + doc_args,
        ),
        _function(
            "inertia_blocks_d2",
            args,
            [
                ("ddI_loc", _derivative(loc, 2), (2, 2, k, k)),
                ("ddI_cpl", _derivative(cpl, 2), (2, 2, k, 2)),
                ("ddI_shp", _derivative(shp, 2), (2, 2, 2, 2)),
            ],
            "Second derivatives d2/dtheta_i dtheta_j before the block axes. " + doc_args,
        ),
    ]
    placed = link_placements(spec, frame)
    poses = sp.Matrix([[pl.phi, pl.p[0], pl.p[1]] for pl in placed])
    pose_args = (*THETA, link.l)
    parts.append(
        _function(
            "link_poses",
            pose_args,
            [("poses", poses, (n, 3))],
            f"(phi, x, y) of each of the {n} links in this frame, (...,{n},3). "
            "Arguments: theta1, theta2, l.",
        )
    )
    for point in spec.points:
        parts.append(
            _function(
                f"point_{point}",
                pose_args,
                [("p", sp.Array(list(point_in_frame(spec, frame, point))), (2,))],
                f"Position of the {point.replace('_', ' ')} in this frame, (...,2). "
                "Arguments: theta1, theta2, l.",
            )
        )
    if k == 1:
        conn = (cpl / loc[0, 0]).applyfunc(sp.simplify)
        dA = sp.Matrix([sp.diff(conn[0, 1], THETA[0]) - sp.diff(conn[0, 0], THETA[1])])
        metric = shp - cpl.T * cpl / loc[0, 0]
        parts.append(
            _function(
                "connection",
                args,
                [("A", conn, (1, 2))],
                "Closed-form connection A = I_cpl / I_loc, (...,1,2). " + doc_args,
            )
        )
        parts.append(
            _function(
                "exterior_derivative",
                args,
                [("dA", sp.Array([dA[0]]), (1,))],
                "Closed-form dA = dA_2/dtheta1 - dA_1/dtheta2, (...,1). " + doc_args,
            )
        )
        parts.append(
            _function(
                "reduced_metric",
                args,
                [("M", metric, (2, 2))],
                "Closed-form reduced metric M = I_shp - I_cpl^T I_cpl / I_loc. " + doc_args,
            )
        )
    header = (
        f'"""Generated code: {spec.name}, frame {frame!r} ({spec.description}).\n\n'
        "DO NOT EDIT. Regenerate with `geoflap derive`; `geoflap derive --check` fails when\n"
        "this file is stale.\n\n"
        f"Source: derivations/*.py, sha256 {source_hash()}\n"
        f"Group rows: {', '.join(spec.frames[frame][1])}; shape variables: "
        f"{', '.join(spec.shape_names)} (arguments theta1, theta2).\n"
        '"""\n\n'
        "import numpy as np\n\n"
        f"MODEL = {spec.name!r}\nFRAME = {frame!r}\n"
        f"GROUP_ROWS = {spec.frames[frame][1]!r}\nN_LINKS = {n}\n"
        f"POINTS = {tuple(spec.points)!r}\nSOURCE_SHA256 = {source_hash()!r}\n\n\n"
        "def _as_arrays(*args):\n"
        "    return tuple(np.asarray(a, dtype=float) for a in args)\n\n\n"
    )
    return header + "\n\n".join(parts)


def module_name(spec: ModelSpec, frame: str) -> str:
    return f"{spec.name}_{frame.replace('-', '_')}"
