"""The thesis controllers: reproduction of eq. 5.29/5.30, 6.10/6.11, 6.19/6.20 and loop properties."""

import math

import control
import numpy as np
import pytest
from scipy import integrate

from plant import NavalVessel, Rudder, rudder_to_roll, thesis_rudder_to_roll
from rhc.autopilot import CourseAutopilot
from rhc.comparators import (
    DiscreteController,
    cheap_control,
    check_on_plant,
    double_notch,
    is_stabilising,
    mirrored_plant,
    sensitivity,
    single_notch,
    thesis_design,
)

G = thesis_rudder_to_roll()

# Printed factors: gain, numerator and denominator factors (monic polynomials).
PRINTED = {
    "5.29": (-67.3329, [[1, 0], [1, 0.4387], [1, 0.3404], [1, 0.04306], [1, 0.1945, 1.074]],
             [[1, 0.3493], [1, 0.01429], [1, 0.3926, 0.6166], [1, 2.5], [1, 2.5]]),
    "5.30": (1.0, [[1, 0.01429], [1, 2.5], [1, 2.5], [1, 0.3926, 0.6166]],
             [[1, 0.01685], [1, 0.3656, 0.2079], [1, 5.024, 15.72]]),
    "6.10": (-21.2733, [[1, 0], [1, 0.04306], [1, 0.4387], [1, 0.1945, 1.074]],
             [[1, 0.3493], [1, 0.1808], [1, 3], [1, 0.6283, 0.6169]]),
    "6.11": (1.0, [[1, 0.1808], [1, 3], [1, 0.6283, 0.6169]], [[1, 0.3234, 0.06987], [1, 3.486, 4.788]]),
    "6.19": (-31.6003, [[1, 0], [1, 0.4387], [1, 0.04306], [1, 1.386, 0.84], [1, 0.1945, 1.074]],
             [[1, 0.3493], [1, 0.1808], [1, 3], [1, 0.78, 0.36], [1, 1.82, 1.96]]),
    "6.20": (1.0, [[1, 0.1808], [1, 3], [1, 0.78, 0.36], [1, 1.82, 1.96]],
             [[1, 0.2758, 0.05559], [1, 1.554, 0.8397], [1, 3.951, 8.197]]),
}


def designed():
    return {
        "5.29": cheap_control(G, math.pi / 4, 0.25, 2.5, 10, 70),
        "6.10": single_notch(G, math.pi / 4, 0.4, 3),
        "6.19": double_notch(G, 0.6, 1.4, 0.65, 3),
    }


def assert_factors_match(roots, factors, rtol):
    """Every printed monic factor has a matching factor among ``roots`` (coefficients within rtol)."""
    roots = list(np.asarray(roots, dtype=complex))
    for f in factors:
        target = np.roots(f)
        picked = []
        for t in target:
            j = int(np.argmin([abs(r - t) for r in roots]))
            picked.append(roots.pop(j))
        ours = np.real(np.poly(picked))
        np.testing.assert_allclose(ours[1:], f[1:], rtol=rtol, atol=1e-4 if f[-1] == 0 else 0)
    assert not roots, f"unmatched roots {roots}"


# Cheap control: the thesis rounded intermediate values (its D(s) = s^2 + 0.3926 s + 0.6166 is not exactly
# pi/4), which leaves differences up to 5.5e-4 relative; the notch designs agree within 4e-4.
TOL = {"5.29": 1e-3, "5.30": 1e-3, "6.10": 5e-4, "6.11": 5e-4, "6.19": 5e-4, "6.20": 5e-4}
PAIRS = {"5.29": "5.30", "6.10": "6.11", "6.19": "6.20"}


@pytest.mark.parametrize("eq", ["5.29", "6.10", "6.19"])
def test_reproduces_printed_controllers_and_sensitivities(eq):
    C = designed()[eq]
    gain, num, den = PRINTED[eq]
    assert C.num[0][0][0] / C.den[0][0][0] == pytest.approx(gain, rel=TOL[eq])
    assert_factors_match(C.zeros(), num, TOL[eq])
    assert_factors_match(C.poles(), den, TOL[eq])
    S = sensitivity(C, G)
    s_eq = PAIRS[eq]
    _, snum, sden = PRINTED[s_eq]
    assert S.num[0][0][0] / S.den[0][0][0] == pytest.approx(1.0, rel=1e-9)
    assert_factors_match(S.zeros(), snum, TOL[s_eq])
    assert_factors_match(S.poles(), sden, TOL[s_eq])
    assert is_stabilising(C, G)


@pytest.mark.parametrize("eq,w_min", [("5.29", 0.9), ("6.10", 0.8), ("6.19", 1.0)])
def test_sensitivity_minimum_and_poisson_integral(eq, w_min):
    C = designed()[eq]
    S = sensitivity(C, G)
    w = np.logspace(-2, 2, 20000)
    mag = np.abs(S(1j * w))
    assert w[np.argmin(mag)] == pytest.approx(w_min, rel=0.2)
    # Poisson integral for the RHP zero q of a stable loop: int log|S(jw)| q/(q^2 + w^2) dw = 0.
    q = 0.1808
    val, _ = integrate.quad(lambda x: math.log(abs(complex(S(1j * x)))) * q / (q * q + x * x), 0, np.inf,
                            limit=500)
    scale, _ = integrate.quad(lambda x: abs(math.log(abs(complex(S(1j * x))))) * q / (q * q + x * x), 0, np.inf,
                              limit=500)
    assert abs(val) < 1e-3 * scale
    # Bode's integral (relative degree of C G >= 2): int_0^inf log|S| dw = 0.
    f = lambda x: math.log(abs(complex(S(1j * x))))  # noqa: E731
    bode = sum(integrate.quad(f, a, b, limit=500)[0] for a, b in ((0, 1), (1, 10), (10, 1e3), (1e3, np.inf)))
    bode_scale = sum(integrate.quad(lambda x: abs(f(x)), a, b, limit=500)[0] for a, b in ((0, 1), (1, 10), (10, 1e3)))
    assert abs(bode) < 2e-3 * bode_scale


@pytest.mark.parametrize("eq,prewarp", [("5.29", math.pi / 4), ("6.10", math.pi / 4), ("6.19", 1.0)])
def test_discrete_versions_track_continuous(eq, prewarp):
    C = designed()[eq]
    dc = DiscreteController(C, 0.25, prewarp=prewarp)
    w = np.linspace(0.01, 2.0, 400)
    cont = np.abs(C(1j * w))
    disc = np.abs(dc.discrete(np.exp(1j * w * 0.25)))
    assert np.max(np.abs(20 * np.log10(disc / cont))) < 1.0
    # The state-space realisation run sample by sample equals the discrete transfer function.
    rng = np.random.default_rng(0)
    phi = rng.normal(size=200)
    out = np.array([dc.roll_command(x) for x in phi])
    _, ref = control.forced_response(dc.discrete, T=np.arange(200) * 0.25, U=phi)
    np.testing.assert_allclose(out, -ref, rtol=1e-8, atol=1e-10)


def test_mirroring_and_redesign_on_our_hull():
    Gt = mirrored_plant(G)
    np.testing.assert_allclose(np.sort(Gt.zeros().real), [-0.3493, -0.1808], rtol=1e-10)
    ours = rudder_to_roll(NavalVessel(), Rudder(), 7.717)
    for C in (cheap_control(ours, math.pi / 4, 0.25, 2.5, 10, 70), single_notch(ours, math.pi / 4, 0.4, 3),
              double_notch(ours, 0.6, 1.4, 0.65, 3)):
        assert check_on_plant(C, ours)
    with pytest.raises(ValueError, match="right-half-plane zero"):
        single_notch(control.tf([1, 1], [1, 2, 1]), 1.0, 0.4, 3)
    with pytest.raises(ValueError, match="wn"):
        single_notch(G, -1.0, 0.4, 3)


def test_design_time_stability_check_warns_or_raises():
    ours = rudder_to_roll(NavalVessel(), Rudder(), 7.717)
    for eq, C in designed().items():
        # The thesis designs (on eq. 2.13) happen to stabilise our hull's linearisation too.
        assert check_on_plant(C, ours, eq)
        # With the rudder sign reversed (a wiring error) the loop is unstable: a warning, or an error if strict.
        reversed_plant = -1 * ours
        with pytest.warns(RuntimeWarning, match="does not stabilise"):
            assert not check_on_plant(C, reversed_plant, eq)
        with pytest.raises(ValueError, match="does not stabilise"):
            check_on_plant(C, reversed_plant, eq, strict=True)


def test_discrete_controller_holds_the_last_roll_angle_through_nan():
    """A NaN roll angle is replaced by the last finite one, and NaN yaw rate or heading count as zero in the
    autopilot: the commands equal scipy's filter of the held sequence."""
    from scipy import signal

    C = single_notch(G, math.pi / 4, 0.4, 3)
    dc = DiscreteController(C, 0.25, prewarp=math.pi / 4, autopilot=CourseAutopilot(kp=0.5, kd=2.0))
    nan = float("nan")
    frames = [[0.0, 0.01, 0.05, 0.02], [nan, nan, 0.04, nan], [nan, nan, nan, nan], [nan, 0.0, nan, 0.0],
              [0.0, 0.0, 0.02, 0.0]]
    held = [0.05, 0.04, 0.04, 0.04, 0.02]
    pd = [0.5 * 0.02 + 2.0 * 0.01, 0.0, 0.0, 0.0, 0.0]
    b, a = _prewarped_tustin(C, 0.25, math.pi / 4)
    expected = -signal.lfilter(b, a, held) + pd
    np.testing.assert_allclose([dc.step(y) for y in frames], expected, rtol=1e-9, atol=1e-12)
    # After reset the filter is at rest and the roll it holds through a NaN is 0, not the last one before:
    # scipy's filter of the held sequence from rest, where a first NaN holds 0.
    dc.reset()
    frames = [[nan, 0.0, nan, 0.0], [0.0, 0.0, 0.03, 0.0], [nan, 0.0, nan, 0.0]]
    expected = -signal.lfilter(b, a, [0.0, 0.03, 0.03])
    np.testing.assert_allclose([dc.step(y) for y in frames], expected, rtol=1e-9, atol=1e-12)


def _prewarped_tustin(C, Ts: float, w: float):
    """``C(s)`` discretised by scipy: Tustin with ``s = (w / tan(w Ts / 2)) (z - 1) / (z + 1)``, which is
    ``scipy.signal.bilinear`` at the sampling rate ``fs = w / (2 tan(w Ts / 2))``."""
    from scipy import signal

    num, den = (np.ravel(np.asarray(c, dtype=float)) for c in (C.num[0][0], C.den[0][0]))
    return signal.bilinear(num, den, fs=w / (2 * math.tan(w * Ts / 2)))


@pytest.mark.parametrize("eq,prewarp", [("5.29", math.pi / 4), ("6.10", math.pi / 4), ("6.19", 1.0)])
def test_discretisation_is_exact_at_the_prewarp_frequency_in_rad_per_s(eq, prewarp):
    """Pre-warped Tustin matches C(j w) exactly at w (rad/s); a pre-warp in Hz would miss by about 1e-2."""
    C = designed()[eq]
    dc = DiscreteController(C, 0.25, prewarp=prewarp)
    exact = complex(C(1j * prewarp))
    assert complex(dc.discrete(np.exp(1j * prewarp * 0.25))) == pytest.approx(exact, rel=1e-9)


@pytest.mark.parametrize("eq,prewarp", [("5.29", math.pi / 4), ("6.19", 1.0)])
def test_comparator_steers_on_the_roll_angle_as_scipy_discretises_it(eq, prewarp):
    """``step(y)`` is ``-C_d`` of the roll angle ``y[2]`` plus the autopilot's ``kp psi + kd r`` (here a
    given PD), with ``C_d`` from scipy (``_prewarped_tustin``, not python-control): the roll rate ``y[0]``, the
    yaw rate and heading of the same frames drive nothing else."""
    from scipy import signal

    C = designed()[eq]
    ap = CourseAutopilot(kp=0.5, kd=2.0)
    dc = DiscreteController(C, 0.25, prewarp=prewarp, autopilot=ap)
    rng = np.random.default_rng(6)
    y = rng.normal(size=(120, 4)) * np.radians([2.0, 0.5, 5.0, 1.0])
    b, a = _prewarped_tustin(C, 0.25, prewarp)
    expected = -signal.lfilter(b, a, y[:, 2]) + 0.5 * y[:, 3] + 2.0 * y[:, 1]
    np.testing.assert_allclose([dc.step(row) for row in y], expected, rtol=1e-7, atol=1e-8)


@pytest.mark.parametrize("k", [1.0, 0.5, 2.0, 0.6])
def test_a_frequency_scale_moves_every_design_frequency_of_the_cheap_controller(k):
    """Eq. 5.29's parameters on a hull rolling ``k`` times as fast: the high-pass ``T s / (T1 s + 1)`` with
    ``T1 = 70 / k`` puts a pole at ``-k / 70`` and the biproper double pole sits at ``-2.5 k`` (rad/s)."""
    from rhc.comparators import thesis_design

    C, w = thesis_design("cheap", G, k)
    poles = np.sort_complex(control.poles(C))
    assert w == pytest.approx(k * math.pi / 4)
    assert np.min(np.abs(poles + k / 70.0)) < 1e-9 * k
    assert np.sum(np.abs(poles + 2.5 * k) < 1e-5 * k) == 2


@pytest.mark.parametrize("k", [1.0, 0.7])
def test_a_frequency_scale_moves_the_notches(k):
    """Eq. 6.10's notch sits at k pi / 4 rad/s (a pole pair of that modulus, the frequency returned); eq. 6.19's
    two notches at 0.6 k and 1.4 k (returned: k); the 3 rad/s roll-off pole stays."""
    from rhc.comparators import thesis_design

    for name, pairs, w_want in (("notch", [k * math.pi / 4], k * math.pi / 4), ("double-notch", [0.6 * k, 1.4 * k], k)):
        C, w = thesis_design(name, G, k)
        assert w == pytest.approx(w_want, rel=1e-12)
        moduli = np.abs(control.poles(C))
        for m in pairs:
            assert np.sum(np.abs(moduli - m) < 1e-9) == 2, (name, m, moduli)
        assert np.sum(np.abs(moduli - 3.0) < 1e-9) == 1


def test_unknown_designs_and_a_still_autopilot_are_refused():
    """Only the thesis designs' names are designs (a name sorting before "cheap" too); a course autopilot of
    zero bandwidth or damping would not steer: refused."""
    from rhc.comparators import THESIS_DESIGN_NAMES, thesis_design

    for bad in ("bang-bang", "adaptive", "Cheap"):
        with pytest.raises(ValueError, match=f"unknown comparator '{bad}'; choose from "
                                             f"{', '.join(THESIS_DESIGN_NAMES)}"):
            thesis_design(bad, G, 1.0)
    for kwargs in ({"bandwidth": 0.0}, {"damping": 0.0}, {"bandwidth": float("nan")}):
        with pytest.raises(ValueError, match="bandwidth and damping must be positive"):
            CourseAutopilot.design(NavalVessel(), Rudder(), 7.717, **kwargs)


def test_a_notch_needs_a_damping_below_one():
    """Eq. 6.6's notch ``s^2 + 2 zeta wn s + wn^2`` is a notch only for zeta < 1: 1 and 1.5 refused."""
    from rhc.comparators import single_notch

    for zeta in (1.0, 1.5):
        with pytest.raises(ValueError, match=f"damping must be < 1 for a notch, got {zeta}"):
            single_notch(G, math.pi / 4, zeta, 3.0)


def test_a_plant_with_a_pole_on_the_imaginary_axis_is_refused():
    """The designs invert the plant's poles, so a pole at 0 (a marginally stable hull) is refused like an
    unstable one, naming it."""
    from rhc.comparators import mirror_rhp_zero

    marginal = control.tf([-1.0, 0.5], [1.0, 1.0, 0.0])  # a right-half-plane zero at 0.5, poles at 0 and -1
    with pytest.raises(ValueError, match=r"plant must be stable .* poles at \[0\.\] 1/s"):
        mirror_rhp_zero(marginal)


def test_the_prewarp_frequency_lies_below_nyquist():
    """Tustin prewarping at w maps tan(w Ts / 2): w must lie in (0, pi / Ts); both ends are refused, a frequency
    just below Nyquist is taken."""
    from rhc.comparators import DiscreteController

    C = control.tf([1.0], [1.0, 1.0])
    for bad in (0.0, math.pi / 0.25):
        with pytest.raises(ValueError, match=r"prewarp must lie in \(0, pi/Ts\)"):
            DiscreteController(C, Ts=0.25, prewarp=bad)
    DiscreteController(C, Ts=0.25, prewarp=0.99 * math.pi / 0.25)


@pytest.mark.parametrize("k", [0.5, 2.0])
def test_the_cheap_design_carried_to_a_hull_k_times_faster_is_the_naval_design_k_times_faster(k):
    """``thesis_design("cheap", G_k, k)`` on ``G_k(s) = G(s / k)`` (the naval vessel's plant, every time scale
    divided by ``k``) is ``C(s / k)``: frequencies multiplied and time constants (the high-pass ``T``, ``T1``)
    divided by ``k``, as documented; and its design frequency is ``k pi / 4``."""
    import control

    from plant.hulls.linearize import rudder_to_roll
    from rhc.comparators import thesis_design

    G = rudder_to_roll(NavalVessel(), Rudder(), 7.717)
    num, den = (np.asarray(c, dtype=float) for c in (G.num[0][0], G.den[0][0]))

    def slower(p):  # coefficients of p(s / k), highest power first
        return p * float(k) ** -np.arange(len(p) - 1, -1, -1.0)

    C1, w1 = thesis_design("cheap", G, 1.0)
    Ck, wk = thesis_design("cheap", control.tf(slower(num), slower(den)), k)
    assert (w1, wk) == (pytest.approx(np.pi / 4), pytest.approx(k * np.pi / 4))
    for w in (0.02, 0.1, 0.4, 1.0, 3.0):
        assert complex(Ck(1j * w * k)) == pytest.approx(complex(C1(1j * w)), rel=1e-9)


def test_the_comparators_and_the_autopilot_refuse_a_bad_design_by_name():
    plant = control.tf([-0.1, 0.05], [1.0, 0.3, 1.3])
    with pytest.raises(ValueError, match=r"CourseAutopilot.kp must be finite"):
        CourseAutopilot(kp=math.nan, kd=1.0)
    with pytest.raises(ValueError, match=r"damping must be < 1 for a notch, got 1.0"):
        double_notch(plant, 0.6, 1.4, 1.0, 3.0)
    with pytest.raises(ValueError, match=r"frequency_scale must be positive"):
        thesis_design("notch", plant, frequency_scale=0.0)


def test_a_comparator_reports_no_solve():
    """A comparator has no optimiser: its telemetry says ``"n/a"`` (``rhc.interface.Telemetry``), not a solve."""
    from rhc.interface import Telemetry

    C, w = thesis_design("notch", thesis_rudder_to_roll())
    dc = DiscreteController(C, 0.25, prewarp=w)
    dc.step(np.array([0.0, 0.0, 0.01, 0.0]))
    assert dc.telemetry == Telemetry("n/a", 0, 0.0, False, 0, {})


@pytest.mark.parametrize("k", [1.0, 2.0])
def test_the_thesis_designs_are_the_documented_parameters(k):
    """``thesis_design``: cheap control eq. 5.29 ``(pi/4, 0.25, 2.5, 10, 70)``, the notch eq. 6.10
    ``(pi/4, 0.4, 3)``, the double notch eq. 6.19 ``(0.6, 1.4, 0.65, 3)`` at 1 rad/s, every frequency times
    ``frequency_scale`` and every time constant over it: the same controllers, frequency by frequency."""
    want = {"cheap": (cheap_control(G, k * math.pi / 4, 0.25, k * 2.5, 10.0 / k, 70.0 / k), k * math.pi / 4),
            "notch": (single_notch(G, k * math.pi / 4, 0.4, 3.0), k * math.pi / 4),
            "double-notch": (double_notch(G, k * 0.6, k * 1.4, 0.65, 3.0), k * 1.0)}
    w = np.array([0.2, 0.5, 0.785, 1.0, 1.4, 3.0]) * k
    for name, (C, prewarp) in want.items():
        got, at = thesis_design(name, G, k)
        assert at == pytest.approx(prewarp, rel=1e-15), name
        np.testing.assert_allclose(got(1j * w), C(1j * w), rtol=1e-9, err_msg=name)
