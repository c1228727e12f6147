"""Receding-horizon rudder-roll control: models for control, cost, condensed QP, controller, comparators."""

from rhc.controller import DEFAULT_OSQP_SETTINGS, RHCController
from rhc.cost import RHCWeights, lqr_gain, stage_weights, terminal_weight
from rhc.model import AugmentedModel, discretize, ship_model
from rhc.qp import condense, constraints, difference_matrix, prediction_matrices

__all__ = [
    "DEFAULT_OSQP_SETTINGS", "AugmentedModel", "RHCController", "RHCWeights", "condense", "constraints",
    "difference_matrix", "discretize", "lqr_gain", "prediction_matrices", "ship_model", "stage_weights",
    "terminal_weight",
]
