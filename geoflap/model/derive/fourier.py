"""Derivation of any planar chain's inertia as an exact trigonometric polynomial (SymPy).

For ``N`` links with per-link symbols ``J_i, m1_i, m2_i, l_i`` and joint angles ``q_1..q_{N-1}``,
every entry of the kinetic-energy matrix ``I_full(q)`` on ``u = [xi_x, xi_y, xi_beta, qdot]``
(``D = N + 2`` velocities, body frame at ``g = e``) is a finite sum

    I_full[a, b](q) = sum_k  C_k[a, b] cos(w_k . q) + S_k[a, b] sin(w_k . q)

with frequencies ``w_k`` in half-integers (joint frames halve the angles) and coefficients
polynomial in the link symbols. The derivation works with planar vectors as complex numbers
and with Laurent polynomials in ``z_j = exp(i q_j / 2)`` (:class:`Laurent`), so it needs no
simplification at all: a product of two such sums is expanded term by term, and ``cos``/``sin``
are read off the paired exponents ``k`` and ``-k``. Link ``i`` (frame coordinates, angle
``phi_i = a_i . q / 2``, centre ``p_i``, both exact) moves with

    Omega_i = xi_beta + dphi_i/dq . qdot,
    V_i = exp(-i phi_i) (xi_x + i xi_y + i xi_beta p_i + dp_i/dq . qdot)   (v_long + i v_trans)

and ``I_full = sum_i J_i w_i w_i^T + m1_i Re c_i Re c_i^T + m2_i Im c_i Im c_i^T``, ``c_i`` the
coefficients of ``V_i`` on ``u``. The shape map ``q = P s + q0`` and all derivatives are
applied at run time to the trigonometric polynomial (:mod:`geoflap.model.chain`), so one
derivation serves every shape map and every set of link parameters of a chain of ``N`` links
in a given frame; :func:`module_text` emits it as a NumPy module.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from pathlib import Path

import sympy as sp
from sympy.printing.numpy import NumPyPrinter

#: A monomial exponent: integer multiples of q_j / 2, one per joint.
Exponent = tuple[int, ...]


class Laurent:
    """A Laurent polynomial ``sum_k c_k z^k`` with SymPy coefficients (a dict ``k -> c_k``)."""

    __slots__ = ("terms",)

    def __init__(self, terms: dict[Exponent, sp.Expr] | None = None) -> None:
        self.terms = {k: c for k, c in (terms or {}).items() if c != 0}

    @classmethod
    def monomial(cls, k: Exponent, c: sp.Expr = sp.S.One) -> Laurent:
        return cls({k: c})

    def __add__(self, other: Laurent) -> Laurent:
        out = dict(self.terms)
        for k, c in other.terms.items():
            out[k] = out.get(k, 0) + c
        return Laurent(out)

    def __neg__(self) -> Laurent:
        return Laurent({k: -c for k, c in self.terms.items()})

    def __sub__(self, other: Laurent) -> Laurent:
        return self + (-other)

    def scale(self, c: sp.Expr) -> Laurent:
        return Laurent({k: c * v for k, v in self.terms.items()})

    def __mul__(self, other: Laurent) -> Laurent:
        out: dict[Exponent, sp.Expr] = {}
        for k1, c1 in self.terms.items():
            for k2, c2 in other.terms.items():
                k = tuple(a + b for a, b in zip(k1, k2, strict=True))
                out[k] = out.get(k, 0) + c1 * c2
        return Laurent(out)

    def conjugate(self) -> Laurent:
        """Complex conjugate for real ``q`` (``z^k -> z^-k``, coefficients conjugated)."""
        return Laurent({tuple(-a for a in k): sp.conjugate(c) for k, c in self.terms.items()})

    def real(self) -> Laurent:
        return (self + self.conjugate()).scale(sp.Rational(1, 2))

    def imag(self) -> Laurent:
        return (self - self.conjugate()).scale(-sp.I / 2)

    def diff(self, j: int) -> Laurent:
        """``d/dq_j`` (``z^k`` has angle ``k . q / 2``)."""
        return Laurent({k: c * sp.I * sp.Rational(k[j], 2) for k, c in self.terms.items()})

    def expanded(self) -> Laurent:
        return Laurent({k: sp.expand(c) for k, c in self.terms.items()})


def link_symbols(n: int) -> tuple[tuple[sp.Symbol, sp.Symbol, sp.Symbol, sp.Symbol], ...]:
    """``(J_i, m1_i, m2_i, l_i)`` for ``i = 1..n`` (positive reals)."""
    return tuple(sp.symbols(f"J_{i} m1_{i} m2_{i} l_{i}", positive=True)
                 for i in range(1, n + 1))


def placements(n: int, kind: str, index: int,
               ls: Iterable[sp.Symbol]) -> tuple[list[Exponent], list[Laurent]]:
    """Angle exponents ``a_i`` (``phi_i = a_i . q / 2``) and complex centres ``p_i`` of every
    link in the frame ``kind:index`` (``"link"`` or ``"joint"``, 1-based)."""
    ls = list(ls)
    nj = n - 1

    def e(j: int, times: int) -> Exponent:
        return tuple(times if i == j else 0 for i in range(nj))

    def add(a: Exponent, b: Exponent) -> Exponent:
        return tuple(x + y for x, y in zip(a, b, strict=True))

    ang: list[Exponent | None] = [None] * n
    pos: list[Laurent | None] = [None] * n
    zero = (0,) * nj
    if kind == "link":
        k = index - 1
        ang[k], pos[k] = zero, Laurent()
        start_up, start_down = k + 1, k - 1
    elif kind == "joint":
        k = index - 1  # joint between links k and k+1 (0-based) sits at the origin
        ang[k], ang[k + 1] = e(k, -1), e(k, 1)
        pos[k] = -Laurent.monomial(ang[k], ls[k])
        pos[k + 1] = Laurent.monomial(ang[k + 1], ls[k + 1])
        start_up, start_down = k + 2, k - 1
    else:
        raise ValueError(f"frame kind must be 'link' or 'joint', got {kind!r}")
    for i in range(start_up, n):
        ang[i] = add(ang[i - 1], e(i - 1, 2))
        pos[i] = (pos[i - 1] + Laurent.monomial(ang[i - 1], ls[i - 1])
                  + Laurent.monomial(ang[i], ls[i]))
    for i in range(start_down, -1, -1):
        ang[i] = add(ang[i + 1], e(i, -2))
        pos[i] = (pos[i + 1] - Laurent.monomial(ang[i + 1], ls[i + 1])
                  - Laurent.monomial(ang[i], ls[i]))
    return ang, pos  # type: ignore[return-value]


def inertia(n: int, kind: str, index: int) -> list[list[Laurent]]:
    """``I_full`` ((N+2) x (N+2) Laurent polynomials, real-valued) of the frame."""
    syms = link_symbols(n)
    ang, pos = placements(n, kind, index, [s[3] for s in syms])
    nj = n - 1
    d = 3 + nj
    full = [[Laurent() for _ in range(d)] for _ in range(d)]
    for i in range(n):
        J, m1, m2, _ = syms[i]
        rot = Laurent.monomial(tuple(-a for a in ang[i]))  # exp(-i phi_i)
        lab = [Laurent.monomial((0,) * nj), Laurent.monomial((0,) * nj, sp.I),
               pos[i].scale(sp.I)] + [pos[i].diff(j) for j in range(nj)]
        c = [(rot * v).expanded() for v in lab]
        re = [v.real().expanded() for v in c]
        im = [v.imag().expanded() for v in c]
        w = [0, 0, 1] + [sp.Rational(ang[i][j], 2) for j in range(nj)]
        for a in range(d):
            for b in range(a, d):
                term = (re[a] * re[b]).scale(m1) + (im[a] * im[b]).scale(m2)
                if w[a] * w[b] != 0:
                    term = term + Laurent.monomial((0,) * nj, J * w[a] * w[b])
                full[a][b] = full[a][b] + term
    for a in range(d):
        for b in range(a, d):
            full[a][b] = full[a][b].expanded()
            full[b][a] = full[a][b]
    return full


def _canonical(k: Exponent) -> bool:
    """True for the representative of ``{k, -k}`` kept (first non-zero entry positive)."""
    for a in k:
        if a:
            return a > 0
    return True


def real_form(p: Laurent) -> dict[Exponent, tuple[sp.Expr, sp.Expr]]:
    """``{w: (C, S)}`` with ``p = sum C cos(w.q/2) + S sin(w.q/2)`` over canonical ``w``."""
    out = {}
    for k in sorted(p.terms):
        if not _canonical(k):
            continue
        neg = tuple(-a for a in k)
        ck, cn = p.terms[k], p.terms.get(neg, sp.Integer(0))
        if k == neg:
            C, S = ck, sp.Integer(0)
        else:
            C, S = sp.expand(ck + cn), sp.expand(sp.I * (ck - cn))
        if C.has(sp.I) or S.has(sp.I):
            raise ArithmeticError(f"entry is not real: {C}, {S}")
        out[k] = (C, S)
    return out


PRINTER = NumPyPrinter({"fully_qualified_modules": True, "allow_unknown_functions": False})


def generator_hash() -> str:
    """sha256 of this file and the runtime (:mod:`geoflap.model.chain`): the cache key's
    generator part."""
    h = hashlib.sha256()
    here = Path(__file__).resolve()
    for path in (here, here.parent.parent / "chain.py"):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def module_text(n: int, kind: str, index: int) -> str:
    """A NumPy module with the trigonometric polynomials of a chain of ``n`` links in frame
    ``kind:index``: ``FREQUENCIES (K, N-1)`` (angles ``w . q``), ``coefficients(J, m1, m2,
    l) -> (C, S)`` of shape ``(K, N+2, N+2)`` each (arguments: arrays of the ``N`` links),
    ``LINK_ANGLES (N, N-1)`` (``phi_i = LINK_ANGLES[i] . q``), ``POSITION_FREQUENCIES
    (Kp, N-1)`` and ``position_coefficients(l) -> (Re, Im) (N, Kp)`` of the link centres."""
    if n < 2:
        raise ValueError(f"a chain needs at least 2 links, got {n}")
    syms = link_symbols(n)
    full = inertia(n, kind, index)
    d = n + 2
    entries = {(a, b): real_form(full[a][b]) for a in range(d) for b in range(a, d)}
    freqs = sorted({k for form in entries.values() for k in form})
    fi = {k: i for i, k in enumerate(freqs)}
    ang, pos = placements(n, kind, index, [s[3] for s in syms])
    pfreqs = sorted({k for p in pos for k in p.terms})
    pi_ = {k: i for i, k in enumerate(pfreqs)}
    exprs, targets = [], []
    for (a, b), form in entries.items():
        for k, (C, S) in form.items():
            for part, value in ((0, C), (1, S)):
                if value != 0:
                    exprs.append(value)
                    targets.append((part, fi[k], a, b))
    subs, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"), order="canonical")

    def pr(e: sp.Expr) -> str:
        return PRINTER.doprint(e).replace("numpy.", "np.")

    def rows(ks: list[Exponent]) -> str:
        return "[" + ", ".join("[" + ", ".join(repr(a / 2) for a in k) + "]" for k in ks) + "]"

    names = [str(s) for group in zip(*syms, strict=True) for s in group]
    lines = [
        f'"""Generated code: planar chain of {n} links, frame {kind}:{index}.\n',
        "DO NOT EDIT. Written by geoflap.model.derive.fourier (derivation on demand) into the",
        "user's cache; geoflap.model.chain evaluates it. Generator sha256 "
        f"{generator_hash()}.",
        '"""\n',
        "import numpy as np\n",
        f"N_LINKS = {n}",
        f"FRAME = {f'{kind}:{index}'!r}",
        f"GENERATOR_SHA256 = {generator_hash()!r}",
        f"#: (K, N-1): entry k of I_full varies as cos/sin(FREQUENCIES[k] . q), {len(freqs)} "
        "frequencies",
        f"FREQUENCIES = np.array({rows(freqs)}, dtype=float).reshape({len(freqs)}, {n - 1})",
        "#: (N, N-1): link angles phi_i = LINK_ANGLES[i] . q in this frame",
        f"LINK_ANGLES = np.array({rows(ang)}, dtype=float).reshape({n}, {n - 1})",
        "#: (Kp, N-1): frequencies of the link centres x + i y",
        f"POSITION_FREQUENCIES = np.array({rows(pfreqs)}, dtype=float).reshape("
        f"{len(pfreqs)}, {n - 1})\n\n",
        "def coefficients(J, m1, m2, l):",
        '    """(C, S), each (K, N+2, N+2): I_full(q) = sum_k C_k cos(w_k.q) + S_k sin(w_k.q) on '
        "[xi_x, xi_y, xi_beta, qdot_1..]. Arguments: per-link arrays (N,) of J, m1, m2, l.\"\"\"",
        f"    {', '.join(names[0:n])}, = np.asarray(J, dtype=float)",
        f"    {', '.join(names[n:2 * n])}, = np.asarray(m1, dtype=float)",
        f"    {', '.join(names[2 * n:3 * n])}, = np.asarray(m2, dtype=float)",
        f"    {', '.join(names[3 * n:4 * n])}, = np.asarray(l, dtype=float)",
    ]
    lines += [f"    {s} = {pr(e)}" for s, e in subs]
    lines.append(f"    out = np.zeros((2, {len(freqs)}, {d}, {d}))")
    for (part, k, a, b), e in zip(targets, reduced, strict=True):
        lines.append(f"    out[{part}, {k}, {a}, {b}] = {pr(e)}")
    lines.append("    out = out + np.swapaxes(out, -1, -2) * (1 - np.eye(" + str(d) + "))")
    lines.append("    return out[0], out[1]\n\n")
    lines += [
        "def position_coefficients(l):",
        '    """(Re, Im), each (N, Kp): link centre i is sum_k (Re + i Im)[i, k] exp(i w_k.q) '
        "with w = POSITION_FREQUENCIES. Argument: per-link array (N,) of l.\"\"\"",
        f"    {', '.join(names[3 * n:4 * n])}, = np.asarray(l, dtype=float)",
        f"    out = np.zeros((2, {n}, {len(pfreqs)}))",
    ]
    for i, p in enumerate(pos):
        for k, c in sorted(p.terms.items()):
            re, im = sp.re(c), sp.im(c)
            if re != 0:
                lines.append(f"    out[0, {i}, {pi_[k]}] = {pr(re)}")
            if im != 0:
                lines.append(f"    out[1, {i}, {pi_[k]}] = {pr(im)}")
    lines.append("    return out[0], out[1]")
    return "\n".join(lines) + "\n"


def latex_document(spec) -> str:
    """A LaTeX document for a chain model (a :class:`geoflap.model.spec.ChainSpec`): its link
    parameters, shape map, the Lagrangian's inertia entries as trigonometric polynomials in
    the joint angles (per-link symbols), and the connection and curvature in terms of them."""
    n = spec.n_links
    kind, index = spec.frame.split(":")
    full = inertia(n, kind, int(index))
    q = sp.symbols(f"q_1:{n}", real=True)
    names = ["\\xi_x", "\\xi_y", "\\xi_\\beta"] + [f"\\dot q_{{{j + 1}}}" for j in range(n - 1)]

    def trig(p: Laurent) -> sp.Expr:
        out = sp.Integer(0)
        for k, (C, S) in real_form(p).items():
            angle = sum(sp.Rational(a, 2) * qj for a, qj in zip(k, q, strict=True))
            out += sp.factor_terms(C) * sp.cos(angle) + sp.factor_terms(S) * sp.sin(angle)
        return out

    symbol_names = {}
    for i, (J, m1, m2, l) in enumerate(link_symbols(n), 1):
        symbol_names.update({J: f"J_{{{i}}}", m1: f"m_{{1,{i}}}", m2: f"m_{{2,{i}}}",
                             l: f"l_{{{i}}}"})

    def tex(e: sp.Expr) -> str:
        return sp.latex(e, symbol_names=symbol_names)

    P = spec.joint_matrix()
    q0 = spec.joint_offsets()
    s = sp.symbols(" ".join(spec.variables), real=True)
    s = s if isinstance(s, tuple) else (s,)
    lines = [
        r"\documentclass{article}",
        r"\usepackage{amsmath,amssymb,geometry}\geometry{margin=2cm}",
        r"\allowdisplaybreaks",
        r"\begin{document}",
        f"\\section*{{geoflap: {spec.name}, a chain of {n} links, frame {kind} {index}}}",
        f"Generated by \\texttt{{geoflap derive --model}} (generator sha256 "
        f"\\texttt{{{generator_hash()[:16]}}}). Link $i$: $m_i = \\rho_{{s,i}} \\pi a_i b_i$, "
        r"$J_i = m_i (a_i^2+b_i^2)/4 + \rho_f \pi (a_i^2-b_i^2)^2/8$, "
        r"$m_{1,i} = m_i + \rho_f \pi b_i^2$, $m_{2,i} = m_i + \rho_f \pi a_i^2$, "
        r"$l_i = a_i + c_i$; joint angles $q_i = \phi_{i+1} - \phi_i$. "
        r"Reconstruction $g^{-1}\dot g = -A(s)\dot s$.",
        r"\subsection*{Links}",
        r"\begin{tabular}{rrrrr} $i$ & $a_i$ & $b_i$ & $c_i$ & $\rho_{s,i}$ \\ \hline",
    ]
    for i, link in enumerate(spec.links, 1):
        lines.append(f"{i} & {link.a:g} & {link.b:g} & {link.c:g} & {link.density:g} \\\\")
    lines += [r"\end{tabular}", f"\n$\\rho_f = {spec.fluid_density:g}$.",
              r"\subsection*{Shape map}"]
    for j in range(n - 1):
        rhs = sum(sp.nsimplify(P[j][a]) * s[a] for a in range(len(s))) + sp.nsimplify(q0[j])
        lines.append(f"$$q_{{{j + 1}}} = {sp.latex(rhs)}$$")
    lines += [
        r"\subsection*{Lagrangian}",
        r"$L = \frac12 u^T \mathbb{I}(q)\, u$ with $u = (" + ", ".join(names) + r")$ and, for "
        r"$a \le b$ (the matrix is symmetric):",
    ]
    for a in range(n + 2):
        for b in range(a, n + 2):
            expr = trig(full[a][b])
            if expr != 0:
                lines.append(f"$$\\mathbb{{I}}_{{{names[a]},{names[b]}}} = {tex(expr)}$$")
    lines += [
        r"\subsection*{Connection and curvature}",
        r"With $T = \mathrm{diag}(I_3, P)$, $P = \partial q/\partial s$, the blocks on "
        r"$(\xi, \dot s)$ are $T^T \mathbb{I} T = [[\mathbb{I}_{loc}, \mathbb{I}_{cpl}], "
        r"[\mathbb{I}_{cpl}^T, \mathbb{I}_{shp}]]$. The mechanical connection is "
        r"$A = \mathbb{I}_{loc}^{-1}\mathbb{I}_{cpl}$ (rows $x, y, \beta$), the reduced "
        r"metric $M = \mathbb{I}_{shp} - \mathbb{I}_{cpl}^T A$, and the curvature "
        r"$DA_{ij} = \partial_i A_j - \partial_j A_i - [A_i, A_j]$ with "
        r"$\partial_i A = \mathbb{I}_{loc}^{-1}(\partial_i \mathbb{I}_{cpl} - "
        r"\partial_i \mathbb{I}_{loc} A)$ and the se(2) bracket "
        r"$[X, Y] = (\omega_X J v_Y - \omega_Y J v_X, 0)$.",
        r"\end{document}",
    ]
    return "\n".join(lines) + "\n"
