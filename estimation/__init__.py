"""Kalman filters: wave shaping-filter identification (slides (5)) and the augmented-state filter (17)-(18)."""

from estimation.augmented_kf import AugmentedKalmanFilter
from estimation.shaping_filter import ShapingFilterEstimator

__all__ = ["AugmentedKalmanFilter", "ShapingFilterEstimator"]
