"""Physical parameters of one link: a slender rigid ellipse in potential flow.

Units: lengths in units of ``a`` by default, densities as mass per area (planar problem),
times in units of the period ``T``. docs/physics.md fixes the formulas:

* solid: ``m = rho_s pi a b``, ``I = m (a^2 + b^2) / 4``;
* added inertia (Newman): ``I_f = rho_f pi (a^2 - b^2)^2 / 8``, ``m1_f = rho_f pi b^2``
  (motion along the major axis), ``m2_f = rho_f pi a^2`` (across it);
* link inertia ``diag(J, m1, m2) = (I + I_f, m + m1_f, m + m2_f)`` on ``(Omega, v_long,
  v_trans)``, joint offset ``l = a + c`` from each centre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class LinkParams:
    """One ellipse: semi-major axis ``a``, aspect ratio ``b/a``, joint gap ``c``, densities."""

    a: float = 1.0
    b_over_a: float = 0.1
    c: float = 0.0
    rho_s: float = 1.0
    rho_f: float = 1.0

    def __post_init__(self) -> None:
        for name in ("a", "b_over_a", "c", "rho_s", "rho_f"):
            value = getattr(self, name)
            if not isinstance(value, int | float) or not math.isfinite(value):
                raise ValueError(f"{name} must be a finite number, got {value!r}")
        if self.a <= 0:
            raise ValueError(f"a (semi-major axis) must be > 0, got {self.a}")
        if not 0 < self.b_over_a < 1:
            raise ValueError(
                f"b_over_a must satisfy 0 < b/a < 1 (b < a: the major axis lies along the "
                f"link), got {self.b_over_a}"
            )
        if self.c < 0:
            raise ValueError(f"c (joint gap beyond the tips) must be >= 0, got {self.c}")
        if self.rho_s < 0:
            raise ValueError(f"rho_s (solid density) must be >= 0, got {self.rho_s}")
        if self.rho_f < 0:
            raise ValueError(f"rho_f (fluid density) must be >= 0, got {self.rho_f}")
        if self.rho_s == 0 and self.rho_f == 0:
            raise ValueError("rho_s and rho_f cannot both be 0: the body would have no inertia")

    @property
    def b(self) -> float:
        """Semi-minor axis ``b``."""
        return self.a * self.b_over_a

    @property
    def mass(self) -> float:
        """Solid mass ``m = rho_s pi a b``."""
        return self.rho_s * math.pi * self.a * self.b

    @property
    def moment_of_inertia(self) -> float:
        """Solid moment of inertia about the centre ``I = m (a^2 + b^2) / 4``."""
        return self.mass * (self.a**2 + self.b**2) / 4

    @property
    def added_inertia(self) -> tuple[float, float, float]:
        """``(I_f, m1_f, m2_f)``: rotational, longitudinal and transverse added inertia."""
        a, b, rf = self.a, self.b, self.rho_f
        return (rf * math.pi * (a**2 - b**2) ** 2 / 8, rf * math.pi * b**2, rf * math.pi * a**2)

    @property
    def inertia(self) -> tuple[float, float, float]:
        """``(J, m1, m2)``: total body-frame inertia on ``(Omega, v_long, v_trans)``."""
        i_f, m1_f, m2_f = self.added_inertia
        return (self.moment_of_inertia + i_f, self.mass + m1_f, self.mass + m2_f)

    @property
    def l(self) -> float:  # noqa: E743 (the paper's symbol)
        """Joint-to-centre distance ``l = a + c``."""
        return self.a + self.c

    def symbols(self) -> tuple[float, float, float, float]:
        """Arguments ``(J, m1, m2, l)`` of the generated functions."""
        return (*self.inertia, self.l)


#: The paper's defaults: ``a = rho_s = rho_f = 1``, ``c = 0``, ``b/a = 0.1``.
PAPER = LinkParams()


@dataclass(frozen=True)
class ChainParams:
    """Per-link parameters of a chain of possibly different ellipses (one fluid density).

    ``links[i]`` is link ``i+1`` in chain order; every link must have the same ``rho_f``.
    """

    links: tuple[LinkParams, ...]

    def __post_init__(self) -> None:
        links = tuple(self.links)
        if len(links) < 2:
            raise ValueError(f"a chain needs at least 2 links, got {len(links)}")
        for i, link in enumerate(links):
            if not isinstance(link, LinkParams):
                raise ValueError(f"links[{i}] must be a LinkParams, got {link!r}")
        if len({link.rho_f for link in links}) != 1:
            raise ValueError(f"every link must have the same fluid density rho_f, got "
                             f"{[link.rho_f for link in links]}")
        object.__setattr__(self, "links", links)

    @classmethod
    def identical(cls, n: int, link: LinkParams = PAPER) -> ChainParams:
        """``n`` copies of one link."""
        return cls((link,) * n)

    @property
    def n_links(self) -> int:
        return len(self.links)

    @property
    def rho_f(self) -> float:
        return self.links[0].rho_f

    def symbols(self) -> tuple[tuple[float, ...], ...]:
        """``(J, m1, m2, l)`` of every link, an ``(N, 4)`` nested tuple."""
        return tuple(link.symbols() for link in self.links)
