"""Spectra, encounter frequency, realisations, RAO loads and the linear roll calibration (seaway issue)."""

import math

import numpy as np
import pytest

from plant import (
    NavalVessel,
    Rudder,
    SeaState,
    WaveRealisation,
    encounter_frequency,
    encounter_roll_spectrum,
    harmonic_sum,
    ittc_spectrum,
    jonswap_spectrum,
    load_force_rao,
    pierson_moskowitz_spectrum,
    scenario,
    spectral_moment,
)
from plant.sea.spectra import ITTC_TP_OVER_T1
from plant.units import DEG

W = np.linspace(1e-3, 40.0, 400_000)


@pytest.mark.parametrize("hs,t1", [(2.5, 7.5), (4.0, 9.5), (1.0, 5.0)])
def test_ittc_height_and_mean_period(hs, t1):
    s = ittc_spectrum(W, hs, t1)
    m0, m1 = spectral_moment(W, s, 0), spectral_moment(W, s, 1)
    assert 4 * math.sqrt(m0) == pytest.approx(hs, rel=5e-3)
    assert 2 * math.pi * m0 / m1 == pytest.approx(t1, rel=5e-3)


def test_jonswap_gamma_one_is_pierson_moskowitz_and_ittc_is_pm():
    np.testing.assert_allclose(jonswap_spectrum(W, 3.0, 9.0, 1.0), pierson_moskowitz_spectrum(W, 3.0, 9.0))
    np.testing.assert_allclose(ittc_spectrum(W, 3.0, 7.0), pierson_moskowitz_spectrum(W, 3.0, ITTC_TP_OVER_T1 * 7.0),
                               rtol=1e-9, atol=1e-14)
    s = jonswap_spectrum(W, 3.0, 9.0, 3.3)
    assert 4 * math.sqrt(spectral_moment(W, s, 0)) == pytest.approx(3.0, rel=0.03)
    assert W[np.argmax(s)] == pytest.approx(2 * math.pi / 9.0, rel=1e-3)


def test_jonswap_by_hand_either_side_of_the_peak():
    """DNV-RP-C205 eq. 3.5.5: S_J = (1 - 0.287 ln gamma) S_PM gamma^exp(-(w - wp)^2 / (2 sigma^2 wp^2)), with
    sigma 0.07 below the peak and 0.09 above, and S_PM = 5/16 Hs^2 wp^4 w^-5 exp(-5/4 (wp/w)^4)."""
    hs, tp, gamma = 3.0, 9.0, 3.3
    wp = 2 * math.pi / tp
    for w, sigma in ((0.9 * wp, 0.07), (1.1 * wp, 0.09), (wp, 0.07)):
        pm = 5 / 16 * hs**2 * wp**4 / w**5 * math.exp(-1.25 * (wp / w) ** 4)
        expected = (1 - 0.287 * math.log(gamma)) * pm * gamma ** math.exp(-((w - wp) ** 2) / (2 * sigma**2 * wp**2))
        assert float(jonswap_spectrum(np.array([w]), hs, tp, gamma)[0]) == pytest.approx(expected, rel=1e-12)


def test_encounter_frequency_mapping():
    w = np.linspace(0.2, 2.5, 50)
    np.testing.assert_allclose(encounter_frequency(w, 7.717, 90 * DEG), w, atol=1e-12)
    assert np.all(encounter_frequency(w, 7.717, 180 * DEG) > w)
    assert np.all(encounter_frequency(w, 7.717, 0.0) < w)
    # Case B (quartering): the encounter roll spectrum peaks near 0.41 rad/s.
    sc = scenario("B")
    grid, s = encounter_roll_spectrum(NavalVessel(), Rudder(), sc.speed, sc.sea, np.linspace(0.01, 2.0, 400))
    assert grid[np.argmax(s)] == pytest.approx(0.41, abs=0.04)


def test_realisation_variance_over_seeds():
    sea = SeaState(2.5, 7.5, 90 * DEG)
    t = np.arange(0.0, 1800.0, 0.5)
    ratios = []
    for seed in range(8):
        r = WaveRealisation.sample(sea, 7.717, seed)
        assert r.omega.size >= 1000
        ratios.append(np.var(r.elevation(t)) / (sea.hs / 4) ** 2)
    # A 30 min record of a narrow-band process holds about T/(2 Tcorr) ~ 60 independent samples of the
    # variance, so one ratio scatters by ~ +-20 %; the mean of eight by ~ 7 %. Both bounds at ~3 sigma.
    assert np.all(np.abs(np.array(ratios) - 1) < 0.45)
    assert abs(np.mean(ratios) - 1) < 0.15
    # The realisation's own variance is the spectrum's m0 up to the band cut-off and the jitter.
    assert WaveRealisation.sample(sea, 7.717, 3).variance == pytest.approx((sea.hs / 4) ** 2, rel=0.05)


def test_realisation_does_not_repeat_within_30_min_and_is_reproducible():
    sea = SeaState(2.5, 7.5, 90 * DEG)
    r = WaveRealisation.sample(sea, 7.717, 11)
    lags = np.arange(100.0, 1800.0, 0.25)
    a2 = r.amplitude**2
    rho = (np.cos(np.outer(lags, r.omega)) @ a2) / a2.sum()
    assert np.abs(rho).max() < 0.3
    # A regular grid with the same bin width would repeat at 2 pi / dw inside 30 min.
    assert 2 * math.pi / r.d_omega < 1800.0
    t = np.linspace(0, 100, 401)
    np.testing.assert_array_equal(r.elevation(t), WaveRealisation.sample(sea, 7.717, 11).elevation(t))
    gen = np.random.default_rng(5)
    assert not np.array_equal(WaveRealisation.sample(sea, 7.717, gen).phase,
                              WaveRealisation.sample(sea, 7.717, gen).phase)


def test_harmonic_sum_fast_path_equals_direct():
    rng = np.random.default_rng(0)
    omega = rng.uniform(-1, 3, 300)
    c = rng.normal(size=(3, 300)) + 1j * rng.normal(size=(3, 300))
    t = np.arange(0, 200, 0.05)
    direct = np.real(c @ np.exp(1j * np.outer(omega, t)))
    np.testing.assert_allclose(harmonic_sum(t, omega, c), direct, atol=1e-9)
    ts = rng.uniform(0, 200, 77)
    np.testing.assert_allclose(harmonic_sum(ts, omega, c), np.real(c @ np.exp(1j * np.outer(omega, ts))), atol=1e-9)


def test_bad_input_names_the_argument():
    with pytest.raises(ValueError, match="hs"):
        SeaState(-1.0, 7.0, 1.0)
    with pytest.raises(ValueError, match="t1"):
        SeaState(2.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="heading"):
        SeaState(2.0, 7.0, 7.0)
    with pytest.raises(ValueError, match="hs"):
        SeaState(float("nan"), 7.0, 1.0)
    with pytest.raises(ValueError, match="speed"):
        load_force_rao().gain(10.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="t1"):
        ittc_spectrum(1.0, 2.0, -3.0)
    with pytest.raises(ValueError, match="scenario"):
        scenario("Z")


def test_the_elevation_at_a_moving_ship_oscillates_at_the_encounter_frequency():
    """One component of 1 m at 0.8 rad/s met from 45 deg off the stern at 5 m/s: at the ship the elevation is
    ``cos(w_e t + eps)`` with ``w_e = w - w^2 U cos(chi) / g`` = 0.5693 rad/s (by hand), not ``cos(w t + eps)``."""
    from dataclasses import replace

    from plant.sea.seaway import SeaState

    sea = SeaState(2.0, 7.0, math.radians(45.0))
    one = WaveRealisation.sample(sea, 5.0, 0, n_components=1)
    w = 0.8
    we = w - w**2 * 5.0 * math.cos(math.radians(45.0)) / 9.81
    assert we == pytest.approx(0.5693, abs=1e-4)
    one = replace(one, omega=np.array([w]), omega_e=np.array([we]), amplitude=np.array([1.0]),
                  phase=np.array([0.3]))
    t = np.linspace(0.0, 60.0, 241)
    np.testing.assert_allclose(one.elevation(t), np.cos(we * t + 0.3), atol=1e-12)


def test_the_spectra_take_a_calm_sea_and_zero_frequency_and_refuse_what_is_not_a_sea():
    """hs = 0 (calm water) gives a zero spectrum and omega = 0 a zero density (each spectrum's limit there);
    a negative height or frequency, or a non-finite one, is refused."""
    from plant.sea.spectra import ittc_spectrum, jonswap_spectrum, pierson_moskowitz_spectrum

    w = np.array([0.0, 0.3, 0.6, 1.2])
    for spectrum, period in ((ittc_spectrum, 7.0), (pierson_moskowitz_spectrum, 9.0), (jonswap_spectrum, 9.0)):
        np.testing.assert_array_equal(spectrum(w, 0.0, period), np.zeros(4))
        s = spectrum(w, 3.0, period)
        assert s[0] == 0.0 and np.all(s[1:] > 0)
        with pytest.raises(ValueError, match="hs .significant wave height. must be >= 0 and finite"):
            spectrum(w, -0.1, period)
        with pytest.raises(ValueError, match="hs .significant wave height. must be >= 0 and finite"):
            spectrum(w, float("nan"), period)
        for bad in (np.array([-0.1, 0.5]), np.array([np.inf])):
            with pytest.raises(ValueError, match="omega must be finite and >= 0"):
                spectrum(bad, 3.0, period)


def test_a_calm_seas_band_is_the_ship_wave_band_and_a_realisation_needs_a_real_speed():
    """A calm sea (hs 0) has no variance to bound: its band is the documented 0.1-3 rad/s; a realisation is
    refused a negative or non-finite ship speed."""
    from plant.sea.seaway import SeaState

    assert SeaState(0.0, 7.0, math.pi / 2).band() == (0.1, 3.0)
    sea = SeaState(2.5, 7.5, math.pi / 2)
    for bad in (-1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="speed must be >= 0 and finite"):
            WaveRealisation.sample(sea, bad, 0, 10)


def test_jonswap_takes_the_ittc_peak_period_and_the_band_leaves_out_its_fraction():
    """Without ``tp`` a JONSWAP sea peaks at the ITTC peak period 1.2958 t1; ``band(f)`` leaves out f of the
    variance, half on each side (quadrature of the ITTC spectrum, whose m0 is hs^2 / 16)."""
    from scipy.integrate import quad

    from plant.sea.seaway import SeaState
    from plant.sea.spectra import ITTC_TP_OVER_T1, ittc_spectrum, jonswap_spectrum

    assert ITTC_TP_OVER_T1 == pytest.approx(1.2958, abs=1e-4)
    w = np.linspace(0.2, 2.5, 50)
    np.testing.assert_allclose(SeaState(2.5, 7.5, math.pi / 2, "jonswap").density(w),
                               jonswap_spectrum(w, 2.5, ITTC_TP_OVER_T1 * 7.5, 3.3), rtol=1e-12)
    sea = SeaState(2.5, 7.5, math.pi / 2)
    lo, hi = sea.band(0.01)
    below = quad(lambda x: float(ittc_spectrum(np.array([x]), 2.5, 7.5)[0]), 1e-6, lo, limit=200)[0]
    above = quad(lambda x: float(ittc_spectrum(np.array([x]), 2.5, 7.5)[0]), hi, 50.0, limit=200)[0]
    m0 = 2.5**2 / 16
    assert below / m0 == pytest.approx(0.005, rel=0.02) and above / m0 == pytest.approx(0.005, rel=0.05)


def test_the_harmonic_sum_off_a_uniform_grid_is_the_direct_sum_over_its_chunks():
    """On times that are not a uniform grid the sum runs in chunks of 2e6 / n_components times: with 1000
    components and 3000 times (two chunks, the second partial) it equals the direct sum."""
    from plant.sea.seaway import harmonic_sum

    rng = np.random.default_rng(3)
    omega = rng.uniform(0.2, 2.0, 1000)
    coeffs = rng.normal(size=1000) + 1j * rng.normal(size=1000)
    t = np.sort(rng.uniform(0.0, 500.0, 3000))
    want = np.real(np.exp(1j * np.outer(t, omega)) @ coeffs)
    np.testing.assert_allclose(harmonic_sum(t, omega, coeffs), want, rtol=1e-9, atol=1e-9)


def test_a_heading_lies_in_0_to_a_full_turn_open_at_the_top():
    """``check_heading``: [0, 2 pi) rad; a full turn is 0 again and is refused as given, as is the float below 0
    (the message in degrees)."""
    from plant.sea.seaway import SeaState, check_heading

    for ok in (0.0, math.pi, math.nextafter(2 * math.pi, 0.0)):
        assert check_heading(ok) == ok
    for bad in (2 * math.pi, -1e-300, math.inf, math.nan):
        with pytest.raises(ValueError, match=r"heading must lie in \[0, 360\) deg"):
            check_heading(bad)
    with pytest.raises(ValueError, match=r"heading must lie in \[0, 360\) deg, got 360 deg"):
        SeaState(hs=3.0, t1=8.0, heading=2 * math.pi)


@pytest.mark.parametrize("call, error, message", [
    (lambda: SeaState(2.5, 7.5, 0.0, "bretschneider"), ValueError, r"spectrum must be one of"),
    (lambda: SeaState(2.5, 7.5, 0.0, "jonswap", tp=0.0), ValueError, r"tp must be positive, got 0.0"),
    (lambda: WaveRealisation.sample("A", 7.7), ValueError, r"sea must be a SeaState"),
    (lambda: WaveRealisation.sample(scenario("A").sea, -0.1), ValueError, r"speed must be >= 0 and finite, got -0.1"),
    (lambda: WaveRealisation.sample(scenario("A").sea, 7.7, 0, n_components=0), ValueError,
     r"n_components must be >= 1"),
    (lambda: jonswap_spectrum([0.5], 2.5, 8.0, gamma=0.99), ValueError, r"gamma must be >= 1, got 0.99"),
])
def test_a_sea_refuses_a_bad_argument_with_its_name_and_reason(call, error, message):
    with pytest.raises(error, match=message):
        call()


@pytest.mark.parametrize("call", [
    lambda: jonswap_spectrum([0.5], 2.5, 8.0, gamma=1.0),                  # >= 1: the Pierson-Moskowitz shape
    lambda: WaveRealisation.sample(scenario("A").sea, 0.0, 0, n_components=1),  # speed >= 0, one component
])
def test_a_sea_accepts_the_values_on_its_documented_boundaries(call):
    call()
