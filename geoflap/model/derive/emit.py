"""Emit plain, vectorised NumPy modules from the symbolic models (run by ``geoflap derive``).

Each model frame becomes ``geoflap/_generated/<model>_<frame>.py`` with:

* ``inertia_blocks(theta1, theta2, J, m1, m2, l) -> (I_loc, I_cpl, I_shp)`` with shapes
  ``(..., k, k)``, ``(..., k, 2)``, ``(..., 2, 2)`` (``k`` group rows of the frame);
* ``inertia_blocks_d1`` -> the same with an axis ``(..., 2, ...)`` for ``d/dtheta_j``;
* ``inertia_blocks_d2`` -> with two axes ``(..., 2, 2, ...)`` for ``d2/dtheta_i dtheta_j``;
* ``inertia_blocks_d3`` -> with three axes ``(..., 2, 2, 2, ...)`` (exact Hessians of costs
  that contain ``dM``, e.g. the discrete torque effort);
* ``inertia_blocks_with_d1``, ``inertia_blocks_d2_d3``: orders 0-1 and 2-3 in one pass each
  (shared subexpressions);
* ``link_poses(theta1, theta2, l) -> (..., N, 3)``: ``(phi, x, y)`` of each link in the frame;
* ``point_<name>(theta1, theta2, l) -> (..., 2)`` for the model's named points;
* for abelian frames (one group row) the closed forms ``connection`` ``(..., 1, 2)``,
  ``exterior_derivative`` ``(..., 1)`` and ``reduced_metric`` ``(..., 2, 2)``, and
  ``curvature_metric_terms``: the polynomial pieces of ``dA`` and ``M / det M`` with their
  gradients, in plain arithmetic (no array construction), so that it also evaluates on
  interval objects (:mod:`geoflap.relax.interval`).

All derivatives are symbolic. Output is deterministic: inputs are built in a fixed order and
``sympy.cse`` runs with canonical ordering, so regeneration is byte-identical.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import sympy as sp
from sympy.printing.numpy import NumPyPrinter

from geoflap.model.derive.chain import (
    THETA,
    ModelSpec,
    inertia_blocks,
    link_placements,
    point_in_frame,
)

HERE = Path(__file__).resolve().parent
#: cos and sin of the base angles: theta1 and theta2 (or theta2/2 in half-angle frames)
C1, S1, C2, S2 = sp.symbols("c1 s1 c2 s2", real=True)
_PHI = sp.Symbol("phi", real=True)


def half_angle(spec: ModelSpec, frame: str) -> bool:
    """True when link orientations in the frame involve ``theta2/2`` (a joint frame)."""
    return any(not pl.phi.coeff(THETA[1]).is_integer for pl in link_placements(spec, frame))


def to_poly(expr: sp.Expr, half: bool) -> sp.Expr:
    """``expr`` as a polynomial in ``c1, s1, c2, s2`` reduced modulo ``s^2 + c^2 = 1``.

    ``c2, s2`` are the cosine and sine of ``theta2/2`` when ``half`` else of ``theta2``.
    """
    base = _PHI if half else THETA[1]
    e = sp.expand(sp.expand_trig(expr.subs(THETA[1], 2 * _PHI) if half else expr))
    e = sp.expand(e.subs({sp.cos(THETA[0]): C1, sp.sin(THETA[0]): S1,
                          sp.cos(base): C2, sp.sin(base): S2}))
    if e.has(THETA[0], THETA[1], _PHI):
        raise ValueError(f"expression is not a trigonometric polynomial in the base angles: {e}")
    return _reduce(e)


def _reduce(e: sp.Expr) -> sp.Expr:
    _, r = sp.reduced(sp.expand(e), [S1**2 + C1**2 - 1, S2**2 + C2**2 - 1], S1, S2, C1, C2)
    return r


def pdiff(p: sp.Expr, j: int, half: bool) -> sp.Expr:
    """Exact ``d/dtheta_j`` of a polynomial in ``c1, s1, c2, s2`` (chain rule)."""
    if j == 0:
        d = -S1 * sp.diff(p, C1) + C1 * sp.diff(p, S1)
    else:
        k = sp.Rational(1, 2) if half else sp.Integer(1)
        d = k * (-S2 * sp.diff(p, C2) + C2 * sp.diff(p, S2))
    return _reduce(d)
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
    base_angles: bool | None = None,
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
    lines.append(f"    _shape = np.broadcast_shapes({', '.join(f'np.shape({a})' for a in args)})")
    used = set().union(*(e.free_symbols for e in flat)) if flat else set()
    if base_angles is not None and used & {C1, S1, C2, S2}:
        arg2 = "0.5 * theta2" if base_angles else "theta2"
        lines.append("    c1, s1 = np.cos(theta1), np.sin(theta1)")
        lines.append(f"    c2, s2 = np.cos({arg2}), np.sin({arg2})")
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


def _plain_function(name: str, args: tuple[sp.Symbol, ...], outputs: list[tuple[str, sp.Expr]],
                    doc: str, half: bool) -> str:
    """A function of plain arithmetic only (``+ - * / **`` and the ``cos``, ``sin`` it is
    given), returning a tuple of scalars or arrays: it also runs on interval objects."""
    exprs = [e for _, e in outputs]
    subs, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"), order="canonical")
    arg_names = ", ".join(str(a) for a in args)
    arg2 = "0.5 * theta2" if half else "theta2"
    lines = [f"def {name}({arg_names}, cos=np.cos, sin=np.sin):", f'    """{doc}"""',
             "    c1, s1 = cos(theta1), sin(theta1)",
             f"    c2, s2 = cos({arg2}), sin({arg2})"]
    lines += [f"    {sym} = {_print(expr)}" for sym, expr in subs]
    lines += [f"    {out} = {_print(expr)}" for (out, _), expr in zip(outputs, reduced,
                                                                      strict=True)]
    lines.append(f"    return {', '.join(out for out, _ in outputs)}")
    return "\n".join(lines) + "\n"


def _derivative(mat: sp.Matrix, order: int, half: bool) -> sp.Array:
    """Derivatives of a matrix of base-angle polynomials: axis j (and i) first."""
    def d(m: sp.Matrix, j: int) -> sp.Matrix:
        return m.applyfunc(lambda p: pdiff(p, j, half))

    if order == 1:
        return sp.Array([d(mat, j).tolist() for j in (0, 1)])
    if order == 2:
        return sp.Array([[d(d(mat, i), j).tolist() for j in (0, 1)] for i in (0, 1)])
    return sp.Array([[[d(d(d(mat, i), j), k).tolist() for k in (0, 1)] for j in (0, 1)]
                     for i in (0, 1)])


def _unique(symbols) -> tuple[sp.Symbol, ...]:
    return tuple(dict.fromkeys(symbols))


def link_arguments(spec: ModelSpec) -> tuple[sp.Symbol, ...]:
    """The parameter arguments of the generated functions: every distinct ``J``, then every
    ``m1``, ``m2`` and ``l`` of the links (``J, m1, m2, l`` for identical links)."""
    return tuple(s for name in ("J", "m1", "m2", "l")
                 for s in _unique(getattr(link, name) for link in spec.links))


def module_text(spec: ModelSpec, frame: str) -> str:
    """Source text of the generated module for one model frame."""
    half = half_angle(spec, frame)
    loc, cpl, shp = (b.applyfunc(lambda e: to_poly(e, half)) for b in inertia_blocks(spec, frame))
    k = loc.shape[0]
    params = link_arguments(spec)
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
            half,
        ),
        _function(
            "inertia_blocks_d1",
            args,
            [
                ("dI_loc", _derivative(loc, 1, half), (2, k, k)),
                ("dI_cpl", _derivative(cpl, 1, half), (2, k, 2)),
                ("dI_shp", _derivative(shp, 1, half), (2, 2, 2)),
            ],
            "First derivatives; axis -3 (or -3 of each block) is d/dtheta_j. " + doc_args,
            half,
        ),
        _function(
            "inertia_blocks_d2",
            args,
            [
                ("ddI_loc", _derivative(loc, 2, half), (2, 2, k, k)),
                ("ddI_cpl", _derivative(cpl, 2, half), (2, 2, k, 2)),
                ("ddI_shp", _derivative(shp, 2, half), (2, 2, 2, 2)),
            ],
            "Second derivatives d2/dtheta_i dtheta_j before the block axes. " + doc_args,
            half,
        ),
        _function(
            "inertia_blocks_d3",
            args,
            [
                ("dddI_loc", _derivative(loc, 3, half), (2, 2, 2, k, k)),
                ("dddI_cpl", _derivative(cpl, 3, half), (2, 2, 2, k, 2)),
                ("dddI_shp", _derivative(shp, 3, half), (2, 2, 2, 2, 2)),
            ],
            "Third derivatives d3/dtheta_i dtheta_j dtheta_k before the block axes. "
            + doc_args,
            half,
        ),
    ]
    parts.append(
        _function(
            "inertia_blocks_d2_d3",
            args,
            [
                ("ddI_loc", _derivative(loc, 2, half), (2, 2, k, k)),
                ("ddI_cpl", _derivative(cpl, 2, half), (2, 2, k, 2)),
                ("ddI_shp", _derivative(shp, 2, half), (2, 2, 2, 2)),
                ("dddI_loc", _derivative(loc, 3, half), (2, 2, 2, k, k)),
                ("dddI_cpl", _derivative(cpl, 3, half), (2, 2, 2, k, 2)),
                ("dddI_shp", _derivative(shp, 3, half), (2, 2, 2, 2, 2)),
            ],
            "inertia_blocks_d2 and inertia_blocks_d3 in one pass (shared subexpressions). "
            + doc_args,
            half,
        )
    )
    parts.append(
        _function(
            "inertia_blocks_with_d1",
            args,
            [("I_loc", loc, (k, k)), ("I_cpl", cpl, (k, 2)), ("I_shp", shp, (2, 2)),
             ("dI_loc", _derivative(loc, 1, half), (2, k, k)),
             ("dI_cpl", _derivative(cpl, 1, half), (2, k, 2)),
             ("dI_shp", _derivative(shp, 1, half), (2, 2, 2))],
            "inertia_blocks and inertia_blocks_d1 in one pass (shared subexpressions). "
            + doc_args,
            half,
        )
    )
    placed = link_placements(spec, frame)
    poses = sp.Matrix([[pl.phi, pl.p[0], pl.p[1]] for pl in placed])
    pose_args = (*THETA, *_unique(link.l for link in spec.links))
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
        q = loc[0, 0]
        conn = cpl / q
        dq = [pdiff(q, j, half) for j in (0, 1)]
        dp = [[pdiff(cpl[0, i], j, half) for j in (0, 1)] for i in (0, 1)]
        # dA = d1 A_2 - d2 A_1 with A_i = P_i / Q (quotient rule)
        dA = ((dp[1][0] * q - cpl[0, 1] * dq[0]) - (dp[0][1] * q - cpl[0, 0] * dq[1])) / q**2
        metric = shp - cpl.T * cpl / q
        parts.append(
            _function(
                "connection",
                args,
                [("A", conn, (1, 2))],
                "Closed-form connection A = I_cpl / I_loc, (...,1,2). " + doc_args,
                half,
            )
        )
        parts.append(
            _function(
                "exterior_derivative",
                args,
                [("dA", sp.Array([dA]), (1,))],
                "Closed-form dA = dA_2/dtheta1 - dA_1/dtheta2, (...,1). " + doc_args,
                half,
            )
        )
        parts.append(
            _function(
                "reduced_metric",
                args,
                [("M", metric, (2, 2))],
                "Closed-form reduced metric M = I_shp - I_cpl^T I_cpl / I_loc. " + doc_args,
                half,
            )
        )
        # the pieces as polynomials, for interval enclosures (few operations, so little
        # overestimation; gradients for the mean-value form): dA = N / q^2 and
        # M / det M = P / R, with P = q M = q I_shp - I_cpl^T I_cpl and R = det of the full
        # inertia [[I_loc, I_cpl], [I_cpl^T, I_shp]] = q det M (Schur complement)
        num = _reduce((dp[1][0] * q - cpl[0, 1] * dq[0]) - (dp[0][1] * q - cpl[0, 0] * dq[1]))
        full = sp.Matrix([[q, cpl[0, 0], cpl[0, 1]], [cpl[0, 0], shp[0, 0], shp[0, 1]],
                          [cpl[0, 1], shp[0, 1], shp[1, 1]]])
        pieces = [("N", num), ("q", q)]
        pieces += [(f"P{a + 1}{b + 1}", _reduce(q * shp[a, b] - cpl[0, a] * cpl[0, b]))
                   for a, b in ((0, 0), (0, 1), (1, 1))]
        pieces.append(("R", _reduce(full.det(method="berkowitz"))))
        terms = []
        for name, poly in pieces:
            terms += [(name, poly)] + [(f"{name}_d{j + 1}", pdiff(poly, j, half)) for j in (0, 1)]
        parts.append(
            _plain_function(
                "curvature_metric_terms",
                args,
                terms,
                "Polynomial pieces with their theta-derivatives (X, X_d1, X_d2 for each), as a "
                "tuple: N, q with dA = N / q^2 (q = I_loc); P11, P12, P22, R with M / det M = "
                "P / R (P = q M, R = det of the full inertia = q det M). Plain arithmetic with "
                "the given cos and sin, so interval objects may be passed for theta1, "
                "theta2. " + doc_args,
                half,
            )
        )
    header = (
        f'"""Generated code: {spec.name}, frame {frame!r} ({spec.description}).\n\n'
        "DO NOT EDIT. Regenerate with `geoflap derive`; `geoflap derive --check` fails when\n"
        "this file is stale.\n\n"
        f"Source: geoflap/model/derive/*.py, sha256 {source_hash()}\n"
        f"Group rows: {', '.join(spec.frames[frame][1])}; shape variables: "
        f"{', '.join(spec.shape_names)} (arguments theta1, theta2).\n"
        f"Inertia blocks are polynomials in c1, s1 = cos, sin(theta1) and c2, s2 = cos, sin("
        f"{'theta2/2' if half else 'theta2'}).\n"
        '"""\n\n'
        "import numpy as np\n\n"
        f"MODEL = {spec.name!r}\nFRAME = {frame!r}\n"
        f"GROUP_ROWS = {spec.frames[frame][1]!r}\nN_LINKS = {n}\n"
        f"POINTS = {tuple(spec.points)!r}\nSOURCE_SHA256 = {source_hash()!r}\n\n\n"
        "def _as_arrays(*args):\n"
        '    """Arrays, except that scalars become Python floats: the many subexpressions in\n'
        "    the parameters alone then cost a float operation each, not a NumPy call.\"\"\"\n"
        "    out = tuple(np.asarray(a, dtype=float) for a in args)\n"
        "    return tuple(float(a) if a.ndim == 0 else a for a in out)\n\n\n"
    )
    return header + "\n\n".join(parts)


def module_name(spec: ModelSpec, frame: str) -> str:
    return f"{spec.name}_{frame.replace('-', '_')}"
