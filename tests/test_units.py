"""The one place degrees, knots and the shared argument checks live (plant.units), against their definitions."""

import math

import numpy as np
import pytest

from plant.units import DEG, KNOT, check_matrix, check_positive, knots_to_ms, to_deg, to_rad


def test_the_conversions_are_their_definitions_on_scalars_and_arrays():
    """pi rad is 180 deg, a knot is one nautical mile (1852 m) an hour; scalars stay floats, arrays arrays."""
    assert DEG == math.pi / 180 and KNOT == 1852 / 3600
    assert to_deg(math.pi) == pytest.approx(180.0, rel=1e-15) and isinstance(to_deg(1), float)
    assert to_rad(180) == pytest.approx(math.pi, rel=1e-15) and isinstance(to_rad(1), float)
    np.testing.assert_allclose(to_deg(np.array([math.pi / 2, -math.pi])), [90.0, -180.0], rtol=1e-15)
    np.testing.assert_allclose(to_rad(to_deg(np.array([0.1, 0.2]))), [0.1, 0.2], rtol=1e-15)
    assert knots_to_ms(15) == pytest.approx(15 * 1852 / 3600, rel=1e-15)


def test_check_positive_takes_the_smallest_positive_float_and_refuses_zero_and_what_is_not_a_real():
    """Positive and finite: 5e-324 is taken; 0, a negative, inf, NaN, a bool and a string are refused, naming
    the argument and its unit."""
    assert check_positive("Ts", 5e-324) == 5e-324 and check_positive("Ts", np.float32(0.25), "s") == 0.25
    for bad in (0, 0.0, -1e-300, math.inf, math.nan, True, "fast", None):
        with pytest.raises(ValueError, match=r"Ts must be a positive finite number in s, got "):
            check_positive("Ts", bad, "s")


def test_check_matrix_refuses_the_wrong_shape_a_non_finite_entry_and_what_is_not_numbers():
    np.testing.assert_array_equal(check_matrix("A", [[1, 2], [3, 4]], (2, 2)), [[1.0, 2.0], [3.0, 4.0]])
    with pytest.raises(ValueError, match=r"A must have shape \(2, 2\), got \(2, 3\)"):
        check_matrix("A", np.zeros((2, 3)), (2, 2))
    with pytest.raises(ValueError, match="A must be finite"):
        check_matrix("A", [[1, np.nan], [0, 1]], (2, 2))
    with pytest.raises(TypeError, match=r"A must be a real matrix of shape \(2, 2\), got str"):
        check_matrix("A", "ab", (2, 2))
