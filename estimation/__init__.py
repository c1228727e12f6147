"""Kalman filters: wave shaping-filter identification (slides (5)) and the augmented-state filter (17)-(18)."""

from estimation.augmented_kf import AugmentedKalmanFilter

__all__ = ["AugmentedKalmanFilter"]
