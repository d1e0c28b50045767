"""The discretised speed problem of the flapper written in CasADi (for the optimiser benchmark).

Independent of geoflap's NumPy code: the inertia blocks come straight from the SymPy
derivation (``geoflap.model.derive``), turned into CasADi expressions by ``sympy.lambdify`` with a
module dictionary that maps the elementary functions onto CasADi's. Then, with ``h = 1/N``
(period 1) and periodic nodes ``q_k``:

    A = I_cpl / I_loc,   M = I_shp - I_cpl^T I_cpl / I_loc         (middle frame, 1-D group)
    L_d(a, b) = (b - a)^T M((a + b)/2) (b - a) / (2h)              (midpoint discrete Lagrangian)
    tau_k = -(D2 L_d(q_{k-1}, q_k) + D1 L_d(q_k, q_{k+1})) / h     (discrete Euler-Lagrange)
    W_1 = h sum_k |tau_k|^2,   D = -sum_k A(qbar_k) . (q_{k+1} - q_k),   f = W_1 / D^4

``D1, D2`` are CasADi's algorithmic derivatives of ``L_d``; IPOPT gets the exact Hessian of
``f`` from CasADi as well.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from geoflap.model.params import PAPER, LinkParams

# everything the lambdified SymPy code may call, mapped onto CasADi
_CASADI_MODULE = {
    "sin": ca.sin, "cos": ca.cos, "tan": ca.tan, "sqrt": ca.sqrt, "exp": ca.exp,
    "log": ca.log, "Abs": ca.fabs, "atan2": ca.atan2, "pi": np.pi,
}


def inertia_function(params: LinkParams = PAPER) -> ca.Function:
    """CasADi function ``theta (2) -> (A (1x2), M (2x2))`` of the flapper's middle frame."""
    import sympy as sp

    from geoflap.model.derive.chain import THETA, inertia_blocks
    from geoflap.model.derive.specs import FLAPPER4

    loc, cpl, shp = inertia_blocks(FLAPPER4, "middle")
    link = FLAPPER4.links[0]
    args = (*THETA, link.J, link.m1, link.m2, link.l)
    used = {f.func.__name__ for b in (loc, cpl, shp) for f in b.atoms(sp.Function)}
    missing = used - set(_CASADI_MODULE)
    if missing:
        raise RuntimeError(f"no CasADi counterpart for SymPy functions {sorted(missing)}")
    flat = [*loc, *cpl, *shp]
    fn = sp.lambdify(args, flat, modules=[_CASADI_MODULE])
    theta = ca.SX.sym("theta", 2)
    vals = fn(theta[0], theta[1], *params.symbols())
    i_loc = vals[0]
    i_cpl = ca.horzcat(vals[1], vals[2])
    i_shp = ca.vertcat(ca.horzcat(vals[3], vals[4]), ca.horzcat(vals[5], vals[6]))
    A = i_cpl / i_loc
    M = i_shp - i_cpl.T @ i_cpl / i_loc
    return ca.Function("inertia", [theta], [A, M], ["theta"], ["A", "M"])


def objective_function(nodes: int, params: LinkParams = PAPER) -> ca.Function:
    """CasADi function ``x (2N) -> (f, W_1, D)``, ``x = (q_0,1, q_0,2, q_1,1, ...)``."""
    n = int(nodes)
    h = 1.0 / n
    inertia = inertia_function(params)
    a, b = ca.SX.sym("a", 2), ca.SX.sym("b", 2)
    _, M_mid = inertia(0.5 * (a + b))
    step = b - a
    L_d = ca.dot(step, M_mid @ step) / (2 * h)
    grads = ca.Function("dL", [a, b], [ca.gradient(L_d, a), ca.gradient(L_d, b)])
    x = ca.SX.sym("x", 2 * n)
    q = [x[2 * k:2 * k + 2] for k in range(n)]
    d1, d2, disp = [], [], 0
    for k in range(n):
        qa, qb = q[k], q[(k + 1) % n]
        g_a, g_b = grads(qa, qb)
        d1.append(g_a)
        d2.append(g_b)
        A_mid, _ = inertia(0.5 * (qa + qb))
        disp -= A_mid @ (qb - qa)
    W = 0
    for k in range(n):
        tau = -(d2[k - 1] + d1[k]) / h  # d2[-1] is step N-1 ending at q_0 (periodic)
        W += h * ca.dot(tau, tau)
    f = W / disp**4
    return ca.Function("speed", [x], [f, W, disp], ["x"], ["f", "W", "D"])


def ipopt_solver(nodes: int, G: np.ndarray, params: LinkParams = PAPER, tol: float = 1e-10,
                 max_iter: int = 3000, hessian: str = "auto") -> ca.Function:
    """``nlpsol('ipopt')`` for ``min f(x)`` s.t. ``G q_k <= h`` at every node (the bounds
    ``ubg`` are given at the call), with exact Hessians.

    ``hessian='auto'``: CasADi's own (default) Hessian of the Lagrangian, by symbolic AD of
    the whole ``f``. ``'structured'``: the same exact Hessian assembled by the quotient rule
    from the sparse Hessians of ``W_1`` and ``D`` (the constraints are linear, so the
    Lagrangian's Hessian is ``lam_f`` times that of ``f``), handed to nlpsol as ``hess_lag``.
    """
    if hessian not in ("auto", "structured"):
        raise ValueError(f"hessian must be 'auto' or 'structured', got {hessian!r}")
    n = int(nodes)
    fun = objective_function(n, params)
    x = ca.SX.sym("x", 2 * n)
    f, W, D = fun(x)
    Gc = ca.DM(np.asarray(G, float))
    g = ca.vertcat(*[Gc @ x[2 * k:2 * k + 2] for k in range(n)])
    opts = {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes",
            "ipopt.tol": tol, "ipopt.max_iter": max_iter}
    if hessian == "structured":
        gW, gD = ca.gradient(W, x), ca.gradient(D, x)
        HW, HD = ca.hessian(W, x)[0], ca.hessian(D, x)[0]
        cross = gW @ gD.T
        H = (HW / D**4 - 4 * (cross + cross.T) / D**5 + 20 * W * (gD @ gD.T) / D**6
             - 4 * W * HD / D**5)
        p, lam_f, lam_g = ca.SX.sym("p", 0), ca.SX.sym("lam_f"), ca.SX.sym("lam_g", g.numel())
        opts["hess_lag"] = ca.Function("nlp_hess_l", [x, p, lam_f, lam_g],
                                       [ca.triu(lam_f * H)],
                                       ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"])
    return ca.nlpsol("ipopt", "ipopt", {"x": x, "f": f, "g": g}, opts)
