"""The SCP's globalisation: a Levenberg-Marquardt parameter with Nielsen's update.

Every QP of the SCP has the Hessian ``H + lambda S`` (``S`` Marquardt's diagonal, the
diagonal of ``H`` floored at ``1e-12`` of its largest entry): ``lambda`` is the trust-region
parameter, the radius of the ellipsoid ``d^T S d`` the step keeps to. After a kept step with
ratio ``r`` of actual to predicted decrease, ``lambda`` is scaled by ``max(decrease, 1 - (2r -
1)^3)`` (Nielsen's rule); after a rejected one by ``nu = 2, 4, 8, ...``; a face on which the
damped Hessian is not positive definite raises it by ``indefinite_raise`` before anything is
evaluated. As ``lambda -> 0`` the steps are Newton's on the active face (the exact Hessian is
never convexified), so the last few converge quadratically.
"""

from __future__ import annotations

import numpy as np

from geoflap.optimize.options import Options


def marquardt_scaling(H: np.ndarray) -> np.ndarray:
    """``S = max(|diag H|, 1e-12 max |diag H|)`` (2N,)."""
    diag = np.diag(H)
    return np.maximum(np.abs(diag), 1e-12 * max(float(np.abs(diag).max()), 1e-300))


class Damping:
    """The Levenberg-Marquardt parameter ``lambda`` and its update (mutable SCP state)."""

    def __init__(self, options: Options):
        self.options = options
        self.lam = float(options.damping_start)
        self.nu = 2.0

    @property
    def collapsed(self) -> bool:
        """``lambda`` beyond ``damping_max``: the trust region has collapsed."""
        return self.lam > self.options.damping_max

    def accepted(self, ratio: float) -> None:
        """A kept step with ratio ``ratio`` of actual to predicted decrease."""
        self.lam *= max(self.options.damping_decrease, 1.0 - (2.0 * min(ratio, 1.0) - 1.0) ** 3)
        self.nu = 2.0

    def rejected(self) -> None:
        """A step whose actual decrease fell short: ``lambda`` grows by 2, 4, 8, ..."""
        self.lam *= self.nu
        self.nu *= 2.0

    def indefinite(self) -> None:
        """The damped Hessian is not positive definite on the face."""
        self.lam *= self.options.indefinite_raise
        self.nu = 2.0

    def failed(self) -> None:
        """The QP failed, or its step predicts no decrease."""
        self.lam *= self.options.failure_raise
        self.nu = 2.0
