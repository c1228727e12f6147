"""The naval vessel's wave-load model (plant.hulls.naval): its force RAO table [MSS2004] as loaded, read
between its grid points, mirrored for waves from starboard and tapered beyond its frequencies. The hull's
dynamics and linearisation are in tests/test_vessel.py."""

import numpy as np
import pytest

from plant import load_force_rao
from plant.hulls.naval import DOFS
from plant.units import DEG


def test_rao_loader_grid_values_continuity_and_symmetry():
    """On a grid point the table's own value; a tiny step in any argument gives a tiny change; waves from
    starboard (chi in (pi, 2 pi)) are those from port at 2 pi - chi with the lateral loads (sway, roll, yaw) of
    the opposite sign and the others the same, at every heading of the table."""
    rao = load_force_rao()
    assert rao.values.shape == (6, 5, 12, 40) and DOFS == ("surge", "sway", "heave", "roll", "pitch", "yaw")
    i, j, k = 3, 5, 17
    g = rao.gain(rao.speeds[i], rao.headings[j], rao.omegas[k], dofs=("sway", "roll", "yaw"))
    np.testing.assert_array_equal(g, rao.values[[1, 3, 5], i, j, k])
    base = rao.gain(7.0, 70 * DEG, 0.9)
    for args in ((7.0 + 1e-7, 70 * DEG, 0.9), (7.0, 70 * DEG + 1e-7, 0.9), (7.0, 70 * DEG, 0.9 + 1e-7)):
        assert np.abs(rao.gain(*args) - base).max() < 1e-4 * np.abs(base).max()
    w = np.array([0.5, 0.8, 1.0])
    for chi in (*rao.headings[1:-1], 120 * DEG):
        a = rao.gain(5.0, chi, w, dofs=DOFS)
        b = rao.gain(5.0, 2 * np.pi - chi, w, dofs=DOFS)
        assert np.abs(a[[1, 3, 5]]).min() > 0
        np.testing.assert_allclose(b, a * np.array([1, -1, 1, -1, 1, -1])[:, None], rtol=1e-12)
        # The default lateral loads are the same rows of the whole set.
        np.testing.assert_array_equal(rao.gain(5.0, 2 * np.pi - chi, w), b[[1, 3, 5]])


def test_beyond_the_tables_frequencies_the_loads_taper():
    """Below the table's lowest frequency the load falls linearly to zero at w = 0; above its highest it falls
    as (w_max / w)^2 from the edge value."""
    rao = load_force_rao()
    lo, hi = rao.omegas[0], rao.omegas[-1]
    edge_lo, edge_hi = rao.gain(6.0, 90 * DEG, lo), rao.gain(6.0, 90 * DEG, hi)
    np.testing.assert_allclose(rao.gain(6.0, 90 * DEG, 0.25 * lo), 0.25 * edge_lo, rtol=1e-12)
    np.testing.assert_array_equal(rao.gain(6.0, 90 * DEG, 0.0), np.zeros(3))
    np.testing.assert_allclose(rao.gain(6.0, 90 * DEG, 2 * hi), edge_hi / 4, rtol=1e-12)


@pytest.mark.parametrize("speed", [-0.1, 8.75, float("nan")])
def test_a_speed_outside_the_tables_range_is_refused(speed):
    with pytest.raises(ValueError, match=r"speed must lie in the RAO table's range \[0, 8.7"):
        load_force_rao().gain(speed, 1.0, 1.0)
