"""The symmetry group of a body frame: SE(2), or the 1-D translation of a symmetric body.

A frame's connection has one row per group component; ``Group.rows`` names them among
``("x", "y", "beta")`` (translation along the frame's x and y axes, rotation). Every algorithm
works with the group through the operations below, so none of them asks which group it has:

* :meth:`Group.embed` a vector of the frame's rows ``(..., k)`` as an se(2) vector ``(..., 3)``
  (missing rows are 0), and :meth:`Group.row` the position of a named row in it;
* :meth:`Group.body_velocity` ``xi = g^-1 dg/dt = -A(s) sdot`` as an se(2) vector;
* :meth:`Group.bracket` the Lie bracket of algebra vectors of the rows (``(..., k)``; zero in a
  commutative group);
* :meth:`Group.holonomy` the product ``e_1 e_2 ... e_S`` of ``S`` group increments (..., S, 3),
  the net motion ``g(0)^-1 g(T)`` of a stroke integrated step by step;
* :meth:`Group.net_rotation` the rotation part ``beta`` of net motions (0 without rotation row);
* ``holonomy_method``: how the net motion of a stroke is computed exactly: ``"line"`` (the
  group is commutative, so ``log g(T) = -closed integral of A ds``, spectrally accurate) or
  ``"magnus"`` (the Lie-group integrator); :mod:`geoflap.dynamics.displacement` maps the name
  to the integrator, as ``solve_ivp`` maps ``method=`` to a solver.

Group elements are always SE(2) triples ``(x, y, beta)`` (:mod:`geoflap.geometry.se2`), so a
translation group's net motion is reported in the same coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The se(2) components in the order every connection and net motion uses.
SE2_ROWS = ("x", "y", "beta")


@dataclass(frozen=True)
class Group:
    """A subgroup of SE(2) kept by a body frame, by the names of its rows.

    ``rows``: ``("x", "y", "beta")`` for SE(2), ``("y",)`` for a translation along ``y`` (the
    flapper's exact reduction in its middle-joint frame). Instances compare by value and
    pickle as data.
    """

    rows: tuple[str, ...]

    def __post_init__(self) -> None:
        rows = tuple(self.rows)
        if not rows or any(r not in SE2_ROWS for r in rows) or len(set(rows)) != len(rows):
            raise ValueError(f"group rows must be distinct names among {SE2_ROWS}, got {rows!r}")
        if "beta" in rows and rows != SE2_ROWS:
            raise ValueError(f"a group with the rotation row must be all of SE(2) "
                             f"{SE2_ROWS}, got {rows!r}")
        object.__setattr__(self, "rows", rows)

    @property
    def k(self) -> int:
        """Dimension of the group (number of connection rows)."""
        return len(self.rows)

    @property
    def commutative(self) -> bool:
        """True for translation groups (no rotation row): brackets vanish."""
        return "beta" not in self.rows

    @property
    def holonomy_method(self) -> str:
        """``"line"`` (commutative: the line integral is the net motion) or ``"magnus"``."""
        return "line" if self.commutative else "magnus"

    @property
    def name(self) -> str:
        return "SE(2)" if self.rows == SE2_ROWS else f"translations along {'/'.join(self.rows)}"

    def row(self, name: str) -> int:
        """Index of row ``name`` in this group's connection rows, with a clear error."""
        if name not in self.rows:
            raise ValueError(f"row {name!r} is not a row of this frame's group {self.name}; "
                             f"choose one of {self.rows}")
        return self.rows.index(name)

    def embed(self, v: np.ndarray) -> np.ndarray:
        """Row vector ``(..., k)`` as an se(2) vector ``(..., 3)`` (missing rows 0)."""
        v = np.asarray(v, dtype=float)
        if self.rows == SE2_ROWS:
            return v
        out = np.zeros(v.shape[:-1] + (3,))
        for j, r in enumerate(self.rows):
            out[..., SE2_ROWS.index(r)] = v[..., j]
        return out

    def restrict(self, X: np.ndarray) -> np.ndarray:
        """The rows of this group of se(2) vectors ``(..., 3)`` -> ``(..., k)``."""
        X = np.asarray(X, dtype=float)
        if self.rows == SE2_ROWS:
            return X
        return X[..., [SE2_ROWS.index(r) for r in self.rows]]

    def body_velocity(self, A: np.ndarray, sdot: np.ndarray) -> np.ndarray:
        """``xi = -A sdot`` as an se(2) vector (..., 3); ``A (..., k, n)``, ``sdot (..., n)``."""
        return self.embed(-np.einsum("...ri,...i->...r", A, sdot))

    def bracket(self, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        """Lie bracket of two algebra vectors given by their rows (..., k)."""
        if self.commutative:
            return np.zeros(np.broadcast_shapes(np.shape(X), np.shape(Y)))
        return _se2().bracket(X, Y)

    def exp(self, X: np.ndarray) -> np.ndarray:
        """Exponential of se(2) vectors (..., 3) (a translation's is itself)."""
        return X if self.commutative else _se2().exp(X)

    def holonomy(self, increments: np.ndarray) -> np.ndarray:
        """Ordered product ``e_1 ... e_S`` of increments (..., S, 3), as ``(x, y, beta)``."""
        if self.commutative:
            return np.sum(increments, axis=-2)
        inc = np.asarray(increments, dtype=float)
        if inc.shape[-2] == 0:
            return np.zeros(inc.shape[:-2] + (3,))
        while inc.shape[-2] > 1:  # the ordered product by pairs (associative): log2(S) passes
            if inc.shape[-2] % 2:
                inc = np.concatenate([inc, np.zeros(inc.shape[:-2] + (1, 3))], axis=-2)
            inc = _se2().compose(inc[..., 0::2, :], inc[..., 1::2, :])
        return inc[..., 0, :]

    def net_rotation(self, g: np.ndarray) -> np.ndarray:
        """The rotation ``beta`` of net motions ``(..., 3)``."""
        return np.asarray(g)[..., 2]


def _se2():
    # imported on use: geoflap.geometry imports the model registry, which imports this module
    from geoflap.geometry import se2

    return se2


SE2 = Group(SE2_ROWS)
