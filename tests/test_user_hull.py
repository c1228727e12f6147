"""A user's hull file as its owner writes it: loading it by path or from the current folder, one-line errors that
say where and what to fix, the loading checks' refusals, the protocol's signatures against every call site, and
the hull's own rudder limits in the controller."""

import ast
import dataclasses
import inspect
import math
import pathlib
import sys

import numpy as np
import pytest
from user_hull_source import VARIANTS, line_of, variant

from plant.hulls.checks import MAX_RUDDER_ANGLE, MAX_RUDDER_RATE, check_vessel
from plant.hulls.interface import Vessel, load_vessel
from plant.units import DEG
from rhc.controller import RHCController
from rhc.model import AugmentedModel

ROOT = pathlib.Path(__file__).resolve().parents[1]


def write_hull(folder: pathlib.Path, stem: str, mistake: str | None = None) -> pathlib.Path:
    path = folder / f"{stem}.py"
    path.write_text(variant(mistake))
    return path


@pytest.fixture
def clean_modules():
    """Forget the hull modules a test imported (each test writes its own file under a new name)."""
    before = set(sys.modules)
    yield
    for name in set(sys.modules) - before:
        if name.startswith("hull_"):
            del sys.modules[name]


def test_a_hull_file_loads_by_path_and_from_the_current_folder(tmp_path, monkeypatch, clean_modules):
    path = write_hull(tmp_path, "hull_path")
    vessel, rudder = load_vessel(f"{path}:Patrol")
    assert vessel.name == "patrol" and rudder.area == 5.0
    monkeypatch.chdir(tmp_path)
    assert str(tmp_path) not in sys.path  # as under the installed 'rrs' script
    write_hull(tmp_path, "hull_cwd")
    vessel, _ = load_vessel("hull_cwd:Patrol")
    assert type(vessel).__module__ == "hull_cwd" and str(tmp_path) not in sys.path
    assert load_vessel("hull_path.py:Patrol")[0].machinery()["max_rate"] == pytest.approx(7 * DEG)


def test_a_hull_file_imports_its_siblings_by_path_as_a_script_would(tmp_path, clean_modules):
    """``path/to/hull_b.py:Deep`` whose file imports ``hull_base`` beside it: found there, as Python finds a
    script's siblings, and the folder is off the path again afterwards."""
    write_hull(tmp_path, "hull_base")
    (tmp_path / "hull_b.py").write_text("from dataclasses import dataclass\n\nfrom hull_base import Patrol\n\n\n"
                                        "@dataclass(frozen=True)\nclass Deep(Patrol):\n    draught: float = 2.9\n")
    vessel, _ = load_vessel(f"{tmp_path / 'hull_b.py'}:Deep")
    assert vessel.name == "patrol" and vessel.draught == 2.9 and str(tmp_path) not in sys.path


@pytest.mark.parametrize("name, message", [
    ("hull_nowhere:Patrol", "cannot import hull_nowhere: it is neither on the Python path nor in the current folder "
                            "({here}); give the file instead, 'path/to/hull_nowhere.py:Patrol'"),
    ("{here}/hull_nofile.py:Patrol", "no file {here}/hull_nofile.py (a relative path starts from the current "
                                     "folder {here})"),
    ("hull_ok:Frigate", "{here}/hull_ok.py has no 'Frigate' (its classes: Patrol, TwinRudder)"),
])
def test_a_hull_that_cannot_be_found_says_where_it_was_looked_for(name, message, tmp_path, monkeypatch,
                                                                  clean_modules):
    monkeypatch.chdir(tmp_path)
    write_hull(tmp_path, "hull_ok")
    name = name.format(here=tmp_path)
    with pytest.raises(ValueError) as exc:
        load_vessel(name)
    assert str(exc.value) == f"vessel {name!r}: " + message.format(here=tmp_path)


def test_a_name_that_is_not_a_class_is_told_so(tmp_path, clean_modules):
    """``module:NAME`` where NAME is a number (a constant of the hull's file, here the knot): said in one line,
    not reported as an error raised by calling it."""
    import plant.units

    with pytest.raises(ValueError) as exc:
        load_vessel("plant.units:KNOT")
    assert str(exc.value) == f"vessel 'plant.units:KNOT': KNOT in {plant.units.__file__} is a float, not a class"
    (tmp_path / "hull_const.py").write_text("GM = 1.2\n")
    with pytest.raises(ValueError, match=r"hull_const.py:GM': GM in .*hull_const.py is a float, not a class$"):
        load_vessel(f"{tmp_path}/hull_const.py:GM")


def test_errors_inside_a_users_hull_are_one_line_with_its_file_and_line(tmp_path, clean_modules):
    path = write_hull(tmp_path, "hull_args", "constructor arguments")
    with pytest.raises(ValueError) as exc:
        load_vessel(f"{path}:Patrol")
    assert str(exc.value) == (f"vessel '{path}:Patrol': Patrol() needs arguments (GM), but a hull is built with "
                              "none: give each a default, or name a subclass that sets them")
    path = write_hull(tmp_path, "hull_raises", "own exception")
    source = path.read_text()
    line = line_of('        raise RuntimeError("rudder data not yet entered")', source)
    with pytest.raises(ValueError) as exc:
        load_vessel(f"{path}:Patrol")
    assert str(exc.value) == (f"vessel '{path}:Patrol': Patrol.default_rudder() raised RuntimeError: rudder data "
                              f"not yet entered (raised at {path}, line {line}, in default_rudder)")
    (tmp_path / "hull_syntax.py").write_text("class Patrol:\n    GM = 1.0 +\n")
    with pytest.raises(ValueError, match=r"importing .*hull_syntax.py failed: SyntaxError: invalid syntax \(at "
                                         r".*hull_syntax.py, line 2\)"):
        load_vessel(f"{tmp_path}/hull_syntax.py:Patrol")
    # math.sqrt of a negative number: the user's line, not the package's, is named.
    path = write_hull(tmp_path, "hull_domain", "math domain")
    vessel, rudder = load_vessel(f"{path}:Patrol")
    line = line_of("        wn = math.sqrt(-self.restoring / Ix)", path.read_text())
    with pytest.raises(ValueError, match="math domain error") as exc:
        check_vessel(vessel, rudder, 6.0)
    from plant.hulls.interface import describe_error

    assert describe_error(exc.value) == (f"ValueError: math domain error (raised at {path}, line {line}, in "
                                         "matrices)")


@pytest.mark.parametrize("mistake, message", [
    ("negative GM", "GM (m) is -0.2, expected positive: a ship with GM <= 0 lists or capsizes (set GM, in m)"),
    ("degrees", f"machinery()['max_angle'] (rad) is 33, expected in (0, {MAX_RUDDER_ANGLE:g}] rad: a larger value "
                "looks like degrees (give rad, e.g. math.radians(...))"),
    ("degrees per second", f"machinery()['max_rate'] (rad/s) is 7, expected in (0, {MAX_RUDDER_RATE:g}] rad/s: a "
                           "larger value looks like degrees (give rad/s, e.g. math.radians(...))"),
    ("zero rudder", "machinery()['max_angle'] (rad) is 0, expected in (0, 1.5708] rad"),
    ("servo in milliseconds", "machinery()['time_constant'] (s) is 400, expected in [0, 10] s: steering servos "
                              "answer in 0.1-2 s, so a larger value looks like milliseconds (give seconds)"),
    # 30 / sqrt(9.81 * 65) = 1.18804 (the hull's 65 m): a 30 kn top speed given as m/s.
    ("speed range in knots", "the Froude number U / sqrt(g L) at the top of speed_range is 1.18804, expected at "
                             "most 1 with 0 <= low < high (got speed_range (4.0, 30.0) m/s, length 65 m): beyond "
                             "it a hull planes, and a range in knots reads 1.94 times too fast (give m/s)"),
])
def test_check_vessel_refuses_the_data_a_linear_hull_would_sail_with(mistake, message, tmp_path, clean_modules):
    path = write_hull(tmp_path, f"hull_{mistake.replace(' ', '_')}", mistake)
    vessel, rudder = load_vessel(f"{path}:Patrol")
    with pytest.raises(ValueError) as exc:
        check_vessel(vessel, rudder, 6.0)
    assert str(exc.value).startswith(f"check_vessel(patrol, 6 m/s): {message}")


def test_a_wrongly_shaped_wave_gain_says_the_shape_it_must_have(tmp_path, clean_modules):
    from plant.scenarios import scenario
    from plant.sea.seaway import WaveRealisation
    from plant.sea.wave_loads import WaveLoads

    vessel, rudder = load_vessel(f"{write_hull(tmp_path, 'hull_shape', 'wave gain shape')}:Patrol")
    want = ("Patrol.wave_gain(rudder, speed, heading, omega) must return finite complex [Y, K, N] loads of shape "
            "(3, n) for the n = {n} frequencies of omega (one column each), got shape ({n},)")
    with pytest.raises(ValueError) as exc:
        check_vessel(vessel, rudder, 6.0)
    assert str(exc.value) == want.format(n=3)
    # Sailing without the checks meets the same message, not numpy's.
    real = WaveRealisation.sample(scenario("A").sea, 6.0, np.random.default_rng(0), 40)
    with pytest.raises(ValueError) as exc:
        WaveLoads.for_vessel(vessel, rudder, real)
    assert str(exc.value) == want.format(n=real.omega.size)


def test_the_hull_as_written_passes_the_checks(tmp_path, clean_modules):
    vessel, rudder = load_vessel(f"{write_hull(tmp_path, 'hull_good')}:Patrol")
    out = check_vessel(vessel, rudder, 6.0)
    assert 2 < out["roll_period"] < 60 and set(VARIANTS) >= {"negative GM", "degrees"}


def _call_sites():
    """Every call in the package of a method of ``Vessel``: (file, line, method, positional count, keywords)."""
    methods = {n for n, v in vars(Vessel).items() if inspect.isfunction(v) and not n.startswith("_")}
    for path in sorted(p for d in ("plant", "rhc", "estimation") for p in (ROOT / d).rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr in methods:
                assert not any(isinstance(a, ast.Starred) for a in node.args), (path, node.lineno)
                yield (path.relative_to(ROOT), node.lineno, node.func.attr, len(node.args),
                       [k.arg for k in node.keywords])


def test_every_call_of_a_vessel_method_matches_the_protocols_signature():
    sites = list(_call_sites())
    called = {m for _, _, m, _, _ in sites}
    assert called == {"default_rudder", "machinery", "simulation_rhs", "lateral_rhs", "wave_gain"}
    assert len(sites) >= 15
    for path, line, method, n_args, keywords in sites:
        signature = inspect.signature(getattr(Vessel, method))
        try:
            signature.bind(None, *range(n_args), **dict.fromkeys(keywords))
        except TypeError as exc:
            pytest.fail(f"{path}:{line} calls {method} with {n_args} positional and {keywords}: {exc}")
    wave_gain = inspect.signature(Vessel.wave_gain)
    assert list(wave_gain.parameters) == ["self", "rudder", "speed", "heading", "omega"]
    # The protocol's wave_gain is what the built-in hulls and the test hulls implement.
    from plant.hulls.container import ContainerShip
    from plant.hulls.naval import NavalVessel

    for cls in (NavalVessel, ContainerShip):
        assert list(inspect.signature(cls.wave_gain).parameters) == list(wave_gain.parameters)


def test_a_controller_for_a_hull_takes_its_rudder_limits(tmp_path, clean_modules):
    vessel, rudder = load_vessel(f"{write_hull(tmp_path, 'hull_limits')}:Patrol")
    model = AugmentedModel.for_ship_load(vessel, rudder, 6.0, np.array([[0.5]]))
    assert (model.u_max, model.rate) == (pytest.approx(33 * DEG), pytest.approx(7 * DEG))
    noise = np.eye(model.n) * 1e-6, np.eye(4) * 1e-6
    ctrl = RHCController(model, *noise)
    assert ctrl.u_max == pytest.approx(33 * DEG) and ctrl.du_max == pytest.approx(7 * DEG * model.Ts)
    # Whatever it is asked, the command stays within the hull's own limits.
    u = [ctrl.step(np.array([0.2, 0.0, 0.3, 0.0])) for _ in range(20)]
    assert max(abs(x) for x in u) <= 33 * DEG and max(abs(np.diff([0.0, *u]))) <= 7 * DEG * model.Ts + 1e-15
    explicit = RHCController(model, *noise, None, 10, 20 * DEG, 5 * DEG)  # the positional signature of old
    assert explicit.u_max == pytest.approx(20 * DEG) and explicit.du_max == pytest.approx(5 * DEG * model.Ts)
    slides = AugmentedModel.for_ship(vessel, rudder, 6.0, np.array([[0.9, 0.2], [-0.2, 0.9]]))
    assert slides.u_max == pytest.approx(33 * DEG)
    # A model from matrices knows no hull: the slides' 25 deg and 20 deg/s, as before.
    bare = AugmentedModel.build_load(model.A[:5, :5], model.B[:5], model.A[:5, 5], np.array([[0.5]]))
    assert bare.u_max is None
    ctrl = RHCController(bare, *noise)
    assert ctrl.u_max == pytest.approx(25 * DEG) and ctrl.du_max == pytest.approx(20 * DEG * 0.25)
    with pytest.raises(ValueError, match="u_max must be a positive finite number in rad"):
        AugmentedModel(model.A, model.B, model.C, model.Ts, model.states, "load", u_max=-1.0)
    assert math.isclose(ctrl.Ts, 0.25)


def test_a_rudder_rate_between_1_and_pi_over_2_rad_s_is_refused_too(tmp_path, clean_modules):
    """``MAX_RUDDER_RATE`` is 1 rad/s (57 deg/s), below the angle's pi/2: a 1.2 rad/s (69 deg/s) steering gear
    is no ship's, while 1.2 rad as an angle (69 deg) would be within the angle's limit."""
    assert MAX_RUDDER_RATE == 1.0 and MAX_RUDDER_ANGLE == pytest.approx(math.pi / 2)
    vessel, rudder = load_vessel(f"{write_hull(tmp_path, 'hull_fast_gear', 'fast steering gear')}:Patrol")
    with pytest.raises(ValueError, match=r"machinery\(\)\['max_rate'\] \(rad/s\) is 1.2, expected in \(0, 1\]"):
        check_vessel(vessel, rudder, 6.0)


def test_a_module_that_fails_its_own_import_is_told_apart_from_one_not_found(tmp_path, monkeypatch,
                                                                            clean_modules):
    """A hull module on the path that imports a missing package reports that import, not "cannot import";
    a file whose name is taken by another imported module is refused, naming it; a file loaded twice is the
    same module (one class); a class asked for that the file lacks lists the file's own classes only."""
    (tmp_path / "hull_needs_pkg.py").write_text("import no_such_package_rrs\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(ValueError, match=r"importing hull_needs_pkg failed: ModuleNotFoundError: No module named "
                                         r"'no_such_package_rrs'"):
        load_vessel("hull_needs_pkg:Hull")
    taken = tmp_path / "json.py"
    taken.write_text(variant(None))
    with pytest.raises(ValueError, match=r"a module named 'json' is already imported from .*; rename the file"):
        load_vessel(f"{taken}:Patrol")
    path = write_hull(tmp_path, "hull_twice")
    a, _ = load_vessel(f"{path}:Patrol")
    b, _ = load_vessel(f"{path}:Patrol")
    assert type(a) is type(b)
    with pytest.raises(ValueError, match=r"has no 'Frigate' \(its classes: Patrol, TwinRudder\)"):
        load_vessel(f"{path}:Frigate")


def test_two_hull_files_of_one_name_in_two_folders_each_load_their_own(tmp_path, clean_modules):
    """``a/hull_same.py`` and ``b/hull_same.py`` (one stem, two folders, either order): each load gives the class
    of the file named, not the module of that name imported before."""
    import inspect

    paths = {}
    for folder, gm in (("b", 1.4), ("a", 1.3)):
        (tmp_path / folder).mkdir()
        paths[folder] = tmp_path / folder / "hull_same.py"
        paths[folder].write_text(variant(None).replace("GM: float = 1.1", f"GM: float = {gm}"))
    assert "GM: float = 1.4" in paths["b"].read_text()
    for order in (("b", "a"), ("a", "b")):
        for folder in order:
            vessel, _ = load_vessel(f"{paths[folder]}:Patrol")
            assert inspect.getfile(type(vessel)) == str(paths[folder])
            assert vessel.GM == {"b": 1.4, "a": 1.3}[folder]


def test_a_hull_class_whose_signature_cannot_be_read_is_built_by_calling_it():
    """``inspect.signature`` raises TypeError for a malformed ``__signature__``; the class is then simply
    called (and a LinearHull with no arguments builds)."""
    from plant.hulls import LinearHull
    from plant.hulls.interface import _build

    # Its own docstring: dataclass would otherwise read the signature to write one (Python 3.11.2 does, without
    # catching the TypeError; 3.11.7 catches it).
    @dataclasses.dataclass(frozen=True)
    class Odd(LinearHull):
        """A hull whose signature cannot be read."""

        name: str = "odd"
        __signature__ = "not a signature"

    with pytest.raises(TypeError):
        inspect.signature(Odd)
    assert isinstance(_build("odd", "Odd", Odd), Odd)


def test_a_missing_class_lists_only_the_file_s_own_classes_and_a_failing_local_module_says_why(
        tmp_path, monkeypatch, clean_modules):
    """The classes a file imports (``dataclasses.Field``, ``plant.hulls.LinearHull``: module names either side
    of the file's own in sort order) are not its own; a module in the current folder whose import raises is
    reported with its error, not as missing."""
    path = tmp_path / "hull_mixed.py"
    path.write_text("from dataclasses import Field\nfrom plant.hulls import LinearHull\n\n\n"
                    "class Corvette(LinearHull):\n    pass\n")
    with pytest.raises(ValueError, match=r"has no 'Frigate' \(its classes: Corvette\)"):
        load_vessel(f"{path}:Frigate")
    on_path = tmp_path / "on_path"
    on_path.mkdir()
    (on_path / "hull_raises.py").write_text("raise RuntimeError('stability booklet missing')\n")
    monkeypatch.syspath_prepend(str(on_path))
    with pytest.raises(ValueError, match=r"importing hull_raises failed: RuntimeError: stability booklet missing"):
        load_vessel("hull_raises:Hull")
    (tmp_path / "hull_broken.py").write_text("raise RuntimeError('hydrostatics not entered yet')\n")
    monkeypatch.chdir(tmp_path)
    # As under the installed rrs script: the current folder is not on the path, the loader looks there itself.
    monkeypatch.setattr(sys, "path", [p for p in sys.path if p not in ("", ".", str(tmp_path))])
    with pytest.raises(ValueError, match=r"importing hull_broken failed: RuntimeError: hydrostatics not entered yet"):
        load_vessel("hull_broken:Hull")


def test_the_roll_checks_refuse_with_the_measured_value():
    """A wave slope factor of 0.1 rolls the template 0.1 / (1 - 1/16) = 0.1067 per wave slope in long beam
    waves, below the documented 0.5-3; a GM of 0.01 m gives a roll period 2 pi / w_n (w_n from ``roll_mode``)
    beyond the documented 2-60 s, and the message states that period."""
    from plant.hulls import LinearHull
    from plant.hulls.checks import ROLL_PERIOD_RANGE, SLOPE_RATIO_RANGE
    from plant.hulls.linearize import roll_mode

    assert SLOPE_RATIO_RANGE == (0.5, 3.0) and ROLL_PERIOD_RANGE == (2.0, 60.0)
    low = r"roll per wave slope at [0-9.]+ rad/s is 0.106[0-9]*, expected in \[0.5, 3\]"
    with pytest.raises(ValueError, match=low):
        check_vessel(LinearHull(effective_slope=0.1), None, 6.0)
    soft = LinearHull(GM=0.01)
    period = 2 * math.pi / roll_mode(soft, None, 6.0)[0]
    with pytest.raises(ValueError, match=rf"the natural roll period \(s\) is {period:.6g}, expected in \[2, 60\]"):
        check_vessel(soft, None, 6.0)


def test_the_heel_per_rudder_angle_is_the_step_response_after_2_s_and_in_the_turn():
    """Check 3's two heels are the unit-step response of ``lateral_model``'s [v, p, r, phi] block, integrated here
    by an ODE solver instead of the check's matrix exponential, at the documented times: 2 s, and a tenth of the
    slowest real mode's time constant (at most 60 s, at least four roll periods)."""
    from scipy.integrate import solve_ivp

    from plant import NavalVessel
    from plant.hulls.linearize import lateral_model, roll_mode

    for vessel, speed in ((NavalVessel(), 7.717), (NavalVessel(), 4.0)):
        A, B, _ = lateral_model(vessel, vessel.default_rudder(), speed)
        A4, B4 = A[:4, :4], B[:4].ravel()
        slow = [abs(e.real) for e in np.linalg.eigvals(A4) if abs(e.imag) < 1e-9 and e.real < 0]
        wn = roll_mode(vessel, None, speed)[0]
        t_turn = max(min(60.0, 0.1 / min(slow)), 4 * 2 * math.pi / wn)
        sol = solve_ivp(lambda t, x, A4=A4, B4=B4: A4 @ x + B4, (0.0, t_turn), np.zeros(4), t_eval=[2.0, t_turn],
                        rtol=1e-11, atol=1e-14)
        out = check_vessel(vessel, None, speed)
        assert out["first_heel_deg_per_deg"] == pytest.approx(sol.y[3, 0], rel=1e-6)
        assert out["steady_heel_deg_per_deg"] == pytest.approx(sol.y[3, 1], rel=1e-6)


def test_a_rudder_that_does_not_steer_as_one_below_the_centre_of_gravity_is_refused():
    """A rudder above the centre of gravity (roll arm -2.61 m) heels the naval vessel the same way first and in
    the turn: refused, stating the product; one of 1e-9 m^2 leaves the heading integrator's eigenvalue 0
    uncontrollable within the PBH tolerance 1e-9 max(1, max |A_ij|) = 1.3e-9 (the PBH matrix's smallest singular
    value is then 3e-11): rank 4."""
    from plant import NavalVessel, Rudder

    with pytest.raises(ValueError, match=r"the product of the first \(2 s\) and the steady heel per rudder angle is "
                                         r"0\.1[0-9]*, expected negative"):
        check_vessel(NavalVessel(), Rudder(roll_arm=-2.61), 7.717)
    with pytest.raises(ValueError, match=r"the PBH rank of \(A, B\) at an eigenvalue with Re >= 0 is 4, expected 5"):
        check_vessel(NavalVessel(), Rudder(area=1e-9), 7.717)


def test_check_vessel_sails_the_middle_of_the_speed_range_by_default():
    """No speed: the middle of ``speed_range`` (0.5 (1.5 m/s + 17 kn) for the naval vessel), not an end of it; both
    ends of every built-in hull's range are sailable (the top is the RAO table's last speed, 17 kn)."""
    from plant import ContainerShip, NavalVessel
    from plant.units import KNOT

    v = NavalVessel()
    assert v.speed_range == (1.5, 17 * KNOT)
    assert check_vessel(v) == check_vessel(v, None, 0.5 * (1.5 + 17 * KNOT))
    assert check_vessel(v)["roll_period"] != check_vessel(v, None, 17 * KNOT)["roll_period"]
    for hull in (NavalVessel(), ContainerShip()):
        for speed in hull.speed_range:
            check_vessel(hull, None, speed)


def test_the_roll_period_and_slope_ranges_are_closed_and_refuse_on_both_sides(monkeypatch):
    """A GM of 40 m gives the template a roll period below 2 s and a wave slope factor of 5 a slope ratio of
    5 / (1 - 1/16) = 5.33 above 3: both refused. A hull exactly at the top of a range passes (the ranges are
    closed): with the range's end moved onto the template's own period and slope ratio, it is accepted."""
    import plant.hulls.checks as checks
    from plant.hulls import LinearHull

    with pytest.raises(ValueError, match=r"the natural roll period \(s\) is 1\.[0-9]+, expected in \[2, 60\]"):
        check_vessel(LinearHull(GM=40.0), None, 6.0)
    with pytest.raises(ValueError, match=r"roll per wave slope at [0-9.]+ rad/s is 5\.3[0-9]*, expected in \[0.5, 3\]"):
        check_vessel(LinearHull(effective_slope=5.0), None, 6.0)
    out = check_vessel(LinearHull(), None, 6.0)
    monkeypatch.setattr(checks, "ROLL_PERIOD_RANGE", (out["roll_period"], out["roll_period"]))
    monkeypatch.setattr(checks, "SLOPE_RATIO_RANGE", (out["slope_ratio"], out["slope_ratio"]))
    monkeypatch.setattr(checks, "ROLL_DAMPING_RANGE", (out["roll_damping"], out["roll_damping"]))
    assert check_vessel(LinearHull(), None, 6.0) == out


def test_a_hull_class_that_raises_when_built_is_one_line_with_its_place(tmp_path, clean_modules):
    """``Cls()`` raising inside the user's file: a ValueError naming the hull, the class and where it raised."""
    (tmp_path / "hull_raises.py").write_text("class Broken:\n    def __init__(self):\n"
                                             "        raise RuntimeError('GM not set yet')\n")
    with pytest.raises(ValueError, match=r"vessel '.*hull_raises.py:Broken': Broken\(\) raised RuntimeError: GM not "
                                         r"set yet \(.*hull_raises.py, line 3"):
        load_vessel(f"{tmp_path / 'hull_raises.py'}:Broken")


ZERO_GAIN = np.zeros(3)


def test_a_hull_class_with_an_array_default_is_built():
    """A class whose arguments all have defaults is built with none, whatever the defaults are (an array's
    ``==`` is elementwise: the check for a missing default asks ``is``)."""
    from plant.hulls.interface import _build

    class Gains:
        def __init__(self, gain=ZERO_GAIN):
            self.gain = gain

    assert np.array_equal(_build("gains.py:Gains", "Gains", Gains).gain, np.zeros(3))


def test_a_hull_class_that_takes_star_args_or_keywords_is_built_with_none():
    """``*args`` and ``**kwargs`` need no argument, so a class taking only them (a subclass passing its
    options on) is built; a named argument without a default is still asked for."""
    from plant.hulls.interface import _build

    class Passes:
        def __init__(self, *args, **kw):
            self.args, self.kw = args, kw

    class Keywords:
        def __init__(self, **kw):
            self.kw = kw

    class Needs:
        def __init__(self, length, **kw):
            self.length = length

    assert _build("p.py:Passes", "Passes", Passes).args == () and _build("k.py:Keywords", "Keywords", Keywords).kw == {}
    with pytest.raises(ValueError, match=r"Needs\(\) needs arguments \(length\)"):
        _build("n.py:Needs", "Needs", Needs)


@pytest.mark.parametrize("hull", ["template", "naval"])
def test_the_rudder_area_check_is_the_area_over_length_times_draught(hull):
    """``check_vessel`` refuses a rudder area above a quarter of L T (the ratio named with its value, area /
    (L T) recomputed here); at a quarter exactly the template's hull (beam / draught 3.3) passes every check,
    and the naval vessel's message does not name the area (its trim-speed check refuses so large a rudder)."""
    from plant import NavalVessel, Rudder
    from plant.hulls import LinearHull, TemplateRudder

    def built(area):
        if hull == "template":
            v = LinearHull(name="t", rudder=TemplateRudder(area))
            return v, v.rudder
        return NavalVessel(), Rudder(area=area)

    v, _ = built(1.0)
    assert v.beam / v.draught > 2
    quarter = 0.25 * v.length * v.draught
    with pytest.raises(ValueError, match=rf"rudder area / \(L T\) is {1.001 * quarter / (v.length * v.draught):g}, "
                                         r"expected at most 0.25"):
        check_vessel(*built(1.001 * quarter), 6.0)
    if hull == "template":  # accepted whole
        check_vessel(*built(quarter), 6.0)
        return
    try:
        check_vessel(*built(quarter), 6.0)
    except ValueError as exc:
        assert "rudder area" not in str(exc)


def _machinery_checked(**machinery):
    """``check_vessel`` of the template's hull whose steering machinery, given as a user's own class may
    report it, is ``machinery`` over the template's."""
    from plant.hulls import LinearHull

    @dataclasses.dataclass(frozen=True)
    class Machinery(LinearHull):
        """The template's hull with its steering machinery given."""

        name: str = "machinery"

        def machinery(self) -> dict:
            return {**super().machinery(), **machinery}

    hull = Machinery()
    return check_vessel(hull, hull.rudder, 6.0)


@pytest.mark.parametrize("given, message", [
    ({"time_constant": 10.0 + 1e-9}, r"in \[0, 10\] s: steering servos answer"),
    ({"time_constant": -1e-9}, r"in \[0, 10\] s"),
    ({"max_rate": 1.0 + 1e-9}, r"in \(0, 1\] rad/s: a larger value looks like degrees"),
    ({"max_angle": math.pi / 2 + 1e-9}, r"in \(0, 1.5708\] rad"),
])
def test_check_vessel_refuses_a_machinery_beyond_its_documented_ranges(given, message):
    with pytest.raises(ValueError, match=message):
        _machinery_checked(**given)


@pytest.mark.parametrize("given", [{"time_constant": 0.0}, {"time_constant": 10.0}, {"max_rate": 1.0}])
def test_check_vessel_accepts_a_machinery_on_its_documented_boundaries(given):
    _machinery_checked(**given)
