"""Receding-horizon rudder-roll control: models for control, cost, condensed QP, controller, comparators."""

from rhc.autopilot import CourseAutopilot
from rhc.comparators import DiscreteController, cheap_control, double_notch, sensitivity, single_notch
from rhc.controller import DEFAULT_OSQP_SETTINGS, RHCController
from rhc.cost import RHCWeights, lqr_gain, stage_weights, terminal_weight
from rhc.model import AugmentedModel, discretize, ship_model
from rhc.qp import condense, constraints, difference_matrix, prediction_matrices

__all__ = [
    "DEFAULT_OSQP_SETTINGS", "AugmentedModel", "CourseAutopilot", "DiscreteController", "RHCController",
    "RHCWeights", "cheap_control", "condense", "constraints", "double_notch", "sensitivity", "single_notch",
    "difference_matrix", "discretize", "lqr_gain", "prediction_matrices", "ship_model", "stage_weights",
    "terminal_weight",
]
