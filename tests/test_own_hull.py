"""A user's own hull, defined here outside the package on the hull template (``plant.hulls.LinearHull``), sails
the whole pipeline: loading checks, identification, the RHC, the thesis comparators and the clairvoyant bound, and
``rrs --vessel module:Class``.

The hull is a 100 m frigate-like ship given by its main particulars (no published source): the template's
linear sway-roll-yaw model with Clarke's manoeuvring derivatives and the long-wave roll moment. Being linear,
its linearisation is known exactly (``LinearHull.matrices``): the package's numerical one must equal it.
"""

import math
from dataclasses import dataclass, replace

import numpy as np
import pytest

from plant import check_vessel, lateral_model, load_vessel
from plant.hulls import LinearHull, TemplateRudder
from plant.scenarios import Scenario
from plant.sea.seaway import SeaState
from plant.units import DEG
from rhc.studies.experiment import ExperimentConfig, Realisation
from rhc.studies.limits import clairvoyant_bound

U0 = 8.0


@dataclass(frozen=True)
class SmallFrigate(LinearHull):
    """The test hull of the module docstring: roll period 2 pi sqrt(1.2 m (0.4 B)^2 / (rho g nabla GM)) = 9.0 s."""

    name: str = "small-frigate"
    length: float = 100.0
    beam: float = 13.0
    draught: float = 4.0
    block_coefficient: float = 0.5
    GM: float = 1.6
    KG: float = 6.0
    speed_range: tuple = (3.0, 12.0)
    max_angle: float = 30 * DEG
    max_rate: float = 15 * DEG
    servo_time_constant: float = 0.5
    rudder: TemplateRudder = TemplateRudder(area=8.0)
    source: str = "tests/test_own_hull.py (the template with a test's particulars)"


def test_loading_through_the_protocol_and_the_checks():
    vessel, rudder = load_vessel("test_own_hull:SmallFrigate")
    assert isinstance(vessel, SmallFrigate) and isinstance(rudder, TemplateRudder)
    out = check_vessel(vessel, rudder, U0)
    period = 2 * math.pi * math.sqrt(1.2 * vessel.mass * (0.4 * vessel.beam) ** 2 / vessel.restoring)
    assert out["roll_period"] == pytest.approx(period, rel=2e-3) and 8.9 < period < 9.1
    with pytest.raises(ValueError, match="speed"):
        check_vessel(vessel, rudder, 20.0)
    with pytest.raises(ValueError, match="missing"):
        from plant.hulls.interface import check_protocol

        check_protocol(TemplateRudder())


def test_numerical_linearisation_equals_the_hull_s_exact_matrices():
    vessel = SmallFrigate()
    rudder = vessel.default_rudder()
    for speed in (4.0, 8.0, 11.0):
        A, B, E = lateral_model(vessel, rudder, speed)
        A0, B0, E0 = vessel.matrices(rudder, speed)
        np.testing.assert_allclose(A, A0, rtol=1e-7, atol=1e-12)
        np.testing.assert_allclose(B, B0, rtol=1e-7, atol=1e-12)
        np.testing.assert_allclose(E, E0, rtol=1e-7, atol=1e-16)


def test_the_whole_pipeline_runs_on_the_user_s_hull():
    """Identification, RHC (with the servo in its model: 0.5 s >= Ts / 2), comparators and the bound; the RHC
    reduces the roll within its bounds, without fallbacks, and no more than the clairvoyant bound allows."""
    vessel = SmallFrigate()
    sc = Scenario("beam", SeaState(3.0, 9.0, 90 * DEG), U0, "small-frigate")
    cfg = ExperimentConfig(scenario=sc, vessel=vessel, duration=150.0)
    assert cfg.identification == pytest.approx(300.0) and cfg.model_servo_time_constant == 0.5
    assert (cfg.u_max, cfg.rate) == (30 * DEG, 15 * DEG)
    real = Realisation(cfg, 3)
    real.evaluate("open")
    for name in ("rhc", "cheap", "notch", "double-notch"):
        real.evaluate(name)
    m = real.measures("rhc")
    assert real.results["open"].state.shape[1] == 6
    assert m.roll_rms_reduction_pct > 20.0
    assert m.bound_violations == 0 and m.fallbacks == 0
    assert np.max(np.abs(real.results["rhc"].delta)) <= cfg.u_max + 1e-12
    bound = clairvoyant_bound(real)
    assert m.roll_rms_reduction_pct <= bound.reduction_pct + 1.0
    for name in ("cheap", "notch", "double-notch"):
        assert np.isfinite(real.measures(name).roll_rms_reduction_pct)


def test_rrs_runs_the_user_s_hull(tmp_path, capsys):
    from rhc.studies.cli import main

    code = main(["run", "--vessel", "test_own_hull:SmallFrigate", "--scenario", "A", "--realisations", "1",
                 "--duration", "60", "--identification", "200", "--scheduler", "none", "--controllers", "rhc",
                 "--rudder-limits", "20,10", "--out", str(tmp_path), "--json", str(tmp_path / "r.json")])
    assert code == 0
    import json

    cfg = json.loads((tmp_path / "r.json").read_text())["config"]
    assert cfg["vessel"] == "test_own_hull:SmallFrigate" and cfg["vessel_parameters"]["name"] == "small-frigate"
    assert cfg["u_max_deg"] == pytest.approx(20.0) and cfg["rate_deg_s"] == pytest.approx(10.0)
    assert main(["run", "--vessel", "no_such_module:Hull", "--scheduler", "none"]) == 2
    assert "cannot import" in capsys.readouterr().err


def test_a_subclass_that_is_not_a_dataclass_or_keeps_the_template_name_is_refused():
    """The two silent slips of a hull file: values on a plain subclass (the dataclass __init__ would write the
    template's over them, GM 1.1 for the 2.5 written) and the template's name carried into tables."""
    from dataclasses import dataclass

    class Plain(LinearHull):
        name = "ferry"
        GM = 2.5

    with pytest.raises(ValueError, match="Plain sets GM, name but is not a dataclass"):
        Plain()

    @dataclass(frozen=True)
    class Unnamed(LinearHull):
        GM: float = 2.5

    with pytest.raises(ValueError, match="Unnamed.name is still 'template'"):
        Unnamed()

    @dataclass(frozen=True)
    class Ferry(LinearHull):
        name: str = "ferry"
        GM: float = 2.5

    assert Ferry().GM == 2.5 and Ferry(GM=2.0).GM == 2.0 and LinearHull().name == "template"


def test_a_speed_range_that_looks_like_knots_is_warned_of_by_its_froude_number():
    """Top speed 20 "m/s" on 120 m is Froude number 20 / sqrt(9.81 * 120) = 0.583 (> 0.45); the template's own
    11 m/s on 90 m is 0.370 and passes quietly. The warning quotes the number to 3 digits, so one just past 0.45
    does not read as 0.45 (15.6 m/s on 120 m: 0.455), and says the top speed in knots (1852 / 3600 m/s a knot) and,
    were it given in knots, in m/s: a fast hull given right tells itself from one given in knots."""
    import warnings

    with pytest.warns(UserWarning) as caught:
        LinearHull(length=120.0, speed_range=(8.0, 20.0))
    text = str(caught[0].message)
    assert text.startswith(f"LinearHull.speed_range tops out at 20 m/s ({20 / (1852 / 3600):.3g} kn), Froude number "
                           "0.583 on 120 m: beyond 0.45")
    assert text.endswith(f"if 20 is the top speed in kn, give {20 * 1852 / 3600:.4g} m/s") and "38.9 kn" in text
    with pytest.warns(UserWarning, match=r"Froude number 0\.455 on 120 m: beyond 0\.45 "):
        LinearHull(length=120.0, speed_range=(8.0, 15.6))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        LinearHull()
        LinearHull(length=120.0, speed_range=(4.0, 15.4))  # Froude number 0.449


def test_the_gyradius_for_a_booklet_roll_period_gives_that_period_to_the_coupling():
    """The newcomer's ferry: 12.9 s, GM 1.8 m, A_44 / I_x 0.2 give k_xx = 12.9 sqrt(9.81 1.8) / (2 pi sqrt 1.2)
    = 7.876 m; the hull built with it rolls in 12.9 s at 15 kn to 1 % (sway-yaw coupling and damping)."""
    from dataclasses import replace

    from plant.hulls import roll_gyradius_for_period
    from plant.hulls.linearize import roll_mode

    k = roll_gyradius_for_period(12.9, 1.8, 0.2)
    assert k == pytest.approx(12.9 * math.sqrt(9.81 * 1.8) / (2 * math.pi * math.sqrt(1.2)), rel=1e-14)
    assert k == pytest.approx(7.876, abs=0.001)
    hull = replace(LinearHull(), length=120.0, beam=21.0, draught=5.4, block_coefficient=0.58, GM=1.8, KG=9.6,
                   roll_gyradius=k, roll_damping=0.06, speed_range=(4.0, 10.5))
    wn, _ = roll_mode(hull, None, 7.717)
    assert 2 * math.pi / wn == pytest.approx(12.9, rel=0.01)
    with pytest.raises(ValueError, match="GM must be a positive number"):
        roll_gyradius_for_period(12.9, -1.0)


# Clarke, Gedling and Hine (1983) as MSS's clarke83.m (Fossen 2021, App. D) writes them: nondimensional on L only.
def _clarke83(L, B, T, Cb):
    S = math.pi * (T / L) ** 2
    return {"Yvdot": -S * (1 + 0.16 * Cb * B / T - 5.1 * (B / L) ** 2),
            "Yrdot": -S * (0.67 * B / L - 0.0033 * (B / T) ** 2),
            "Nvdot": -S * (1.1 * B / L - 0.041 * (B / T)),
            "Nrdot": -S * (1 / 12 + 0.017 * Cb * (B / T) - 0.33 * (B / L)),
            "Yv": -S * (1 + 0.4 * Cb * (B / T)), "Yr": -S * (-1 / 2 + 2.2 * (B / L) - 0.08 * (B / T)),
            "Nv": -S * (1 / 2 + 2.4 * (T / L)), "Nr": -S * (1 / 4 + 0.039 * (B / T) - 0.56 * (B / L))}


def test_the_templates_model_is_clarke_83_dimensioned_as_mss_does_with_the_documented_levers():
    """A 89 m, C_B 0.658 hull at 6 m/s: the derivatives are MSS clarke83.m's; the sway-yaw rows are
    ``-M^-1 (N + C)`` with MSS's dimensional ``M = M_RB + M_A`` and ``N`` plus the rigid-body Coriolis ``m U r``
    in sway; the roll row is the lateral force at ``z_H = KG - T/2`` below G (``K = -z_H Y``) over
    ``I_x = 1.2 m (0.4 B)^2`` with the roll mode of ``GM`` and the damping ratio; the rudder's lift is
    ``0.5 rho (s U)^2 A C_L_alpha`` at ``x_R = -L/2``, ``z_R = KG - T/2`` (the documented defaults)."""
    from plant.hulls.template import clarke_derivatives

    L, B, T, Cb, KG, GM, U, rho, g = 89.0, 20.0, 6.5, 0.658, 7.8, 3.0, 6.0, 1025.0, 9.81
    for dims in ((L, B, T, Cb), (90.0, 13.0, 4.2, 0.5), (175.0, 25.4, 8.5, 0.559)):
        ours, mss = clarke_derivatives(*dims), _clarke83(*dims)
        assert ours.keys() == mss.keys() and all(ours[k] == pytest.approx(mss[k], rel=1e-13) for k in mss)
    hull = LinearHull(name="psv", length=L, beam=B, draught=T, block_coefficient=Cb, GM=GM, KG=KG,
                      speed_range=(2.0, 7.5))
    A, Bm, _ = hull.matrices(hull.rudder, U)
    c = _clarke83(L, B, T, Cb)
    m = rho * Cb * L * B * T
    Iz = m * (0.25 * L) ** 2
    Tm, Ti = np.diag([1.0, 1.0 / L]), np.diag([1.0, L])
    MA = 0.5 * rho * L**3 * Ti @ Ti @ (Tm @ -np.array([[c["Yvdot"], c["Yrdot"]], [c["Nvdot"], c["Nrdot"]]]) @ Ti)
    N = 0.5 * rho * L**2 * U * Ti @ Ti @ (Tm @ -np.array([[c["Yv"], c["Yr"]], [c["Nv"], c["Nr"]]]) @ Ti)
    M = np.diag([m, Iz]) + MA
    C = np.array([[0.0, m * U], [0.0, 0.0]])
    np.testing.assert_allclose(A[np.ix_([0, 2], [0, 2])], -np.linalg.solve(M, N + C), rtol=1e-12)
    Ix, zH = 1.2 * m * (0.4 * B) ** 2, KG - T / 2
    Yv, Yr = 0.5 * rho * L**2 * U * c["Yv"], 0.5 * rho * L**3 * U * c["Yr"]
    wn = math.sqrt(rho * g * Cb * L * B * T * GM / Ix)
    np.testing.assert_allclose(A[1, :4], [-zH * Yv / Ix, -2 * 0.08 * wn, -zH * Yr / Ix, -wn**2], rtol=1e-12)
    r = hull.rudder
    Yd = 0.5 * rho * (r.slipstream * U) ** 2 * r.area * r.lift_slope
    np.testing.assert_allclose(Bm[[0, 2], 0], np.linalg.solve(M, [Yd, -L / 2 * Yd]), rtol=1e-12)
    assert Bm[1, 0] == pytest.approx(-zH * Yd / Ix, rel=1e-12)
    # The machinery and water of the class's docstring.
    assert hull.machinery() == {"max_angle": pytest.approx(30 * DEG, rel=1e-15),
                                "max_rate": pytest.approx(10 * DEG, rel=1e-15), "time_constant": 0.4}
    assert (hull.rho, hull.g) == (1025.0, 9.81)
    assert hull.deck_point == (0.0, -5.0)  # the docstring's centreline point 5 m above G (z down)
    assert "default 30 deg,\n        10 deg/s and 0.4 s" in LinearHull.__doc__ and "default 1025" in LinearHull.__doc__


def test_the_templates_wave_moment_is_the_long_wave_roll_moment_by_hand():
    """``LinearHull.wave_gain``: no sway force or yaw moment, and the roll moment per metre of wave amplitude
    ``j r_e rho g nabla GM k sin(chi) sin(x) / x`` with ``x = k L cos(chi) / 2`` and ``k = omega^2 / g`` (the
    module docstring), by hand with ``math.sin`` at headings and frequencies where ``x`` passes pi (the moment's
    sign turns) and where it is 0 (beam seas: no cancellation along the hull)."""
    hull = LinearHull(name="psv", length=89.0, beam=20.0, draught=6.5, block_coefficient=0.658, GM=3.0, KG=7.8,
                      speed_range=(2.0, 7.5), effective_slope=0.7)
    w = np.array([0.3, 0.6, 0.9, 1.2, 1.5])
    for chi in (math.pi / 2, math.pi / 3, 3 * math.pi / 4, 0.2):
        got = hull.wave_gain(hull.rudder, 6.0, chi, w)
        assert got.shape == (3, 5) and not np.any(got[[0, 2]])
        for i, wi in enumerate(w):
            k = wi * wi / 9.81
            x = 0.5 * k * 89.0 * math.cos(chi)
            sinc = 1.0 if x == 0.0 else math.sin(x) / x
            want = 0.7 * 1025.0 * 9.81 * hull.displacement * 3.0 * k * math.sin(chi) * sinc
            assert got[1, i] == pytest.approx(1j * want, rel=1e-12, abs=1e-9 * abs(want) + 1e-12)
    x_top = 0.5 * 1.5**2 / 9.81 * 89.0 * math.cos(0.2)
    assert x_top > math.pi and hull.wave_gain(hull.rudder, 6.0, 0.2, np.array([1.5]))[1, 0].imag < 0


@pytest.mark.parametrize("key, most", [("max_angle", math.pi / 2), ("max_rate", 1.0)])
def test_the_machinery_limits_are_accepted_up_to_their_documented_tops_and_refused_a_hair_beyond(key, most):
    """Check 0: ``max_angle`` in (0, pi/2] rad and ``max_rate`` in (0, 1] rad/s, closed at the top, in the
    template and in ``check_vessel``; the next float up is refused as degrees."""
    check_vessel(LinearHull(**{key: most}))
    assert LinearHull(**{key: most}).machinery()[key] == most

    @dataclass(frozen=True)
    class Beyond(LinearHull):
        def machinery(self) -> dict:
            return {**super().machinery(), key: math.nextafter(most, 4.0)}

    with pytest.raises(ValueError, match=rf"machinery\(\)\['{key}'\].* a larger value looks like degrees"):
        check_vessel(Beyond(name="beyond"))


def test_without_a_kg_the_template_takes_the_wall_sided_km_minus_gm():
    """``KG=None``: ``KG = KM - GM`` with the wall-sided ``KM = T/2 + B^2 / (12 C_B T)`` (the field's docstring:
    ``KB`` half the draught, ``BM = I_T / nabla`` with ``I_T = L B^3 / 12`` and ``nabla = C_B L B T``), worked by
    hand; and the roll lever ``z_H = KG - T/2`` follows it."""
    L, B, T, Cb, GM = 89.0, 20.0, 6.5, 0.658, 3.0
    hull = LinearHull(name="psv", length=L, beam=B, draught=T, block_coefficient=Cb, GM=GM, KG=None,
                      speed_range=(2.0, 7.5))
    km = T / 2 + (L * B**3 / 12) / (Cb * L * B * T)
    assert hull.kg == pytest.approx(km - GM, rel=1e-12)
    given = replace(hull, KG=km - GM)
    np.testing.assert_allclose(hull.matrices(hull.rudder, 6.0)[0], given.matrices(given.rudder, 6.0)[0], rtol=1e-12)
    assert replace(hull, KG=7.8).kg == 7.8


def test_a_field_the_template_does_not_have_is_warned_of_and_changes_nothing():
    """A subclass's misspelt field (``breadth`` for ``beam``) is named in a warning pointing at the line that built
    the hull, and the template's beam stays: what the warning says; a subclass that only sets the template's own
    fields is not warned of."""
    import warnings

    @dataclass(frozen=True)
    class Osv(LinearHull):
        name: str = "osv"
        breadth: float = 20.0

    with pytest.warns(UserWarning, match=r"^Osv adds fields the template does not read: breadth; unless a method "
                                         r"of Osv reads them they change nothing") as caught:
        hull = Osv()
    assert hull.beam == LinearHull().beam == 13.0
    # The warning points at the line that built the hull (here), not inside the dataclass machinery.
    assert [(w.filename, w.lineno) for w in caught] == [(__file__, caught[0].lineno)]
    assert open(__file__).read().splitlines()[caught[0].lineno - 1].strip() == "hull = Osv()"

    @dataclass(frozen=True)
    class Wide(LinearHull):
        name: str = "wide"
        beam: float = 20.0

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert Wide().beam == 20.0


def test_template_refuses_bad_particulars():
    with pytest.raises(ValueError, match="block_coefficient"):
        LinearHull(block_coefficient=1.2)
    with pytest.raises(ValueError, match="GM|beam"):
        LinearHull(beam=-3.0)
    with pytest.raises(ValueError, match="unknown keys"):
        LinearHull(derivatives={"Yvv": -0.01})
    # Values in the wrong unit, refused naming the member: percent, degrees, deg/s, milliseconds, knots order.
    for field, value in (("roll_damping", 6.0), ("max_angle", 35.0), ("max_rate", 12.0),
                         ("servo_time_constant", 500.0), ("speed_range", (10.0, 3.0))):
        with pytest.raises(ValueError, match=field):
            LinearHull(**{field: value})
    LinearHull(roll_damping=0.99, max_angle=math.pi / 2, max_rate=1.0, servo_time_constant=10.0)
    # A servo time constant below 0 is no servo (0 is the ideal, purely rate-limited one).
    for value in (-0.4, -1e-9):
        with pytest.raises(ValueError, match=rf"LinearHull.servo_time_constant must be >= 0 s, got {value!r}"):
            LinearHull(servo_time_constant=value)
    assert LinearHull(servo_time_constant=0.0).machinery()["time_constant"] == 0.0


def test_the_load_columns_are_the_inverse_sway_yaw_mass_matrix_and_the_roll_inertia():
    """``E`` maps the loads ``[Y, K, N]`` to accelerations: with the template's added masses (Clarke's
    ``Y_vdot'`` .. ``N_rdot'`` made dimensional by ``rho / 2 L^3 .. L^5``), ``M [v', r']' = [Y, N]'`` with
    ``M = [[m - Y_vdot, -Y_rdot], [-N_vdot, I_z - N_rdot]]``, so ``M`` times E's sway and yaw rows is the identity
    on the sway force and yaw moment; the roll moment reaches the roll rate alone, as ``1 / I_x``."""
    hull = SmallFrigate()
    _, _, E = hull.matrices(hull.default_rudder(), U0)
    c, L, half = hull.coefficients(), hull.length, 0.5 * hull.rho
    M = np.array([[hull.mass - half * L**3 * c["Yvdot"], -half * L**4 * c["Yrdot"]],
                  [-half * L**4 * c["Nvdot"], hull.yaw_inertia - half * L**5 * c["Nrdot"]]])
    assert abs(M[0, 1] - M[1, 0]) > 0.01 * abs(M[0, 1])  # not symmetric: a transposed inverse shows
    np.testing.assert_allclose(M @ E[[0, 2]][:, [0, 2]], np.eye(2), rtol=0, atol=1e-12)
    assert E[1, 1] == pytest.approx(1 / hull.roll_inertia, rel=1e-15)
    assert not E[1, [0, 2]].any() and not E[[0, 2], 1].any() and not E[3:].any()
