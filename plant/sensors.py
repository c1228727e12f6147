"""Motion sensors: ``y = [p, r, phi, psi] + n`` with white Gaussian noise (slides eq. (9), DESIGN.md section 5).

Default standard deviations: 0.05 deg/s (roll rate), 0.05 deg/s (yaw rate), 0.05 deg (roll), 0.1 deg
(heading). The noise is drawn from a ``numpy.random.Generator``, so a seed reproduces it.
"""

from __future__ import annotations

import numpy as np

from plant.units import DEG

DEFAULT_NOISE_STD = (0.05 * DEG, 0.05 * DEG, 0.05 * DEG, 0.1 * DEG)


class Sensors:
    """White-noise sensors for ``[p, r, phi, psi]``.

    Parameters
    ----------
    noise_std : sequence of 4 floats
        Standard deviations in rad/s, rad/s, rad, rad (>= 0).
    seed : int, numpy.random.Generator or None
    """

    def __init__(self, noise_std=DEFAULT_NOISE_STD, seed=None) -> None:
        std = np.asarray(noise_std, dtype=float)
        if std.shape != (4,) or np.any(~np.isfinite(std)) or np.any(std < 0):
            raise ValueError(f"noise_std must be 4 non-negative numbers, got {noise_std}")
        self.noise_std = std
        self.rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)

    @property
    def covariance(self) -> np.ndarray:
        """``R = diag(noise_std^2)``; a floor of 1e-12 keeps it positive definite for noiseless sensors."""
        return np.diag(np.maximum(self.noise_std**2, 1e-12))

    def measure(self, p: float, r: float, phi: float, psi: float) -> np.ndarray:
        """One noisy measurement of the true motion."""
        return np.array([p, r, phi, psi]) + self.noise_std * self.rng.standard_normal(4)
