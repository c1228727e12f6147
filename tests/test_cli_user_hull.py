"""rrs on a user's hull file (tests/user_hull_source.py: rudder 33 deg, 7 deg/s, speeds 3.9-19.4 kn): the checks
before sailing, exit statuses scripts can trust, the hull's own limits and speeds in every command, the studies'
sea options, and a table a person reads."""

import json
import sys
from pathlib import Path

import pytest
from user_hull_source import line_of, variant

from plant.units import KNOT
from rhc.studies.cli import main

QUICK = ["--realisations", "1", "--duration", "10", "--identification", "60", "--scheduler", "none"]
COMMANDS = (["run", "--controllers", "open"], ["horizon-study", "--horizons", "1"], ["compare"],
            ["operability", "--speeds", "15", "--headings", "90", "--hs", "2.5"])


@pytest.fixture
def hull(tmp_path):
    """Write the hull (or one of its mistakes) under a new module name; return its ``--vessel`` value."""
    names = []

    def write(mistake=None):
        stem = f"hull_cli_{len(names)}"
        path = tmp_path / f"{stem}.py"
        path.write_text(variant(mistake))
        names.append(stem)
        return f"{path}:Patrol"

    yield write
    for stem in names:
        sys.modules.pop(stem, None)


def rrs(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err.strip()


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: c[0])
def test_every_study_checks_the_hull_first_and_refuses_with_its_message(command, hull, tmp_path, capsys):
    vessel = hull("negative GM")
    code, out, err = rrs([*command, "--vessel", vessel, *QUICK, "--out", str(tmp_path)], capsys)
    assert code == 2 and out == ""
    assert err == (f"rrs: error: --vessel {vessel} fails the loading checks at 15 kn: check_vessel(patrol, 7.71667 "
                   "m/s): GM (m) is -0.2, expected positive: a ship with GM <= 0 lists or capsizes (set GM, in m); "
                   "fix the hull, or sail it anyway with --no-check")


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: c[0])
def test_no_command_takes_a_rudder_beyond_the_hulls_own(command, hull, tmp_path, capsys):
    vessel = hull()
    for limits in ("34,7", "33,7.5"):
        code, _, err = rrs([*command, "--vessel", vessel, "--rudder-limits", limits, *QUICK, "--out", str(tmp_path)],
                           capsys)
        assert code == 2
        assert err == (f"rrs: error: --rudder-limits {limits}: beyond the patrol steering machinery's own 33,7 (deg, "
                       "deg/s); give at most 33,7")
    code, _, err = rrs([*command, "--vessel", vessel, "--rudder-limits", "0.6,0.2", *QUICK], capsys)
    assert code == 2 and err == ("rrs: error: argument --rudder-limits: '0.6,0.2': an angle below 1 deg or a rate "
                                 "below 1 deg/s looks like radians; give degrees, DEG,DEG_PER_S (0.6,0.2 rad would "
                                 "be 34.4,11.5)")


def test_a_run_on_the_hull_sails_at_its_own_limits_and_speeds(hull, tmp_path, capsys):
    vessel, js = hull(), tmp_path / "r.json"
    # 18 kn: beyond the naval vessel's 17 kn, within this hull's 19.4 kn.
    code, out, err = rrs(["run", "--vessel", vessel, "--speed", "18", "--controllers", "rhc,notch", "--realisations",
                          "1", "--duration", "60", "--identification", "100", "--scheduler", "none", "--out",
                          str(tmp_path), "--json", str(js)], capsys)
    assert code == 0 and err == ""
    data = json.loads(js.read_text())
    cfg = data["config"]
    assert cfg["u_max_deg"] == pytest.approx(33) and cfg["rate_deg_s"] == pytest.approx(7)
    assert cfg["no_check"] is False and cfg["sea"]["speed_kn"] == 18
    # The RHC used the rudder it was allowed, and no more; the notch's linear law asks for more (violations).
    rhc = next(r for r in data["runs"] if r["controller"] == "rhc")
    assert rhc["bound_violations"] == 0 and 6.9 < rhc["max_abs_rudder_rate_deg_s"] <= 7.0
    assert max(r["max_abs_rudder_deg"] for r in data["runs"]) <= 33.0
    assert max(r["max_abs_rudder_rate_deg_s"] for r in data["runs"]) <= 7.0
    # A table within 100 columns, a legend, and no slides' line (they are the naval vessel's).
    table = out[out.index("controller"):out.index("Cheap-control")]
    assert max(len(line) for line in table.splitlines()) <= 100
    flat = " ".join(out.split())  # the legend is wrapped at 100 columns
    assert "viol: commands outside the rudder bounds" in flat and "fallbacks: steps where the QP hit its budget" in flat
    assert "Slides" not in out and "MII Rice" not in out
    code, out, err = rrs(["run", "--vessel", vessel, "--speed", "20", *QUICK], capsys)
    assert code == 2 and err == ("rrs: error: --speed 20 kn lies outside the patrol model's speed range 3.89-19.4 kn "
                                 "(2-10 m/s)")


def test_wide_table_and_the_slides_line_only_for_the_naval_vessels_case_a(tmp_path, capsys):
    code, out, _ = rrs(["run", "--controllers", "open", "--wide", *QUICK, "--out", str(tmp_path)], capsys)
    assert code == 0 and "MII Rice" in out and max(len(x) for x in out.splitlines() if "|" in x) > 200
    assert "MII Rice: the same from Rice's formula" in " ".join(out.split())  # the wide columns' legend
    assert "Slides, case A on their vessel" in out
    code, out, _ = rrs(["run", "--controllers", "open", "--speed", "12", *QUICK, "--out", str(tmp_path)], capsys)
    assert code == 0 and "Slides" not in out  # not case A's sea


def test_a_users_hulls_own_error_of_any_type_is_one_line_and_a_fault_of_the_package_its_traceback(
        tmp_path, capsys, monkeypatch):
    """An exception of any type raised in a user's hull file (here a ZeroDivisionError in its matrices, unchecked)
    is one line naming its file and line, status 2; one raised inside the package itself (here a TypeError of a
    subcommand called with the wrong arguments) is not caught: its traceback is for the package's developers."""
    import math

    from rhc.studies.cli import run as run_command

    old = "        wn = math.sqrt(self.restoring / Ix)"
    source = variant().replace(old, "        wn = math.sqrt(self.restoring / Ix) / 0.0")
    path = tmp_path / "hull_cli_zero.py"
    path.write_text(source)
    try:
        code, _, err = rrs(["run", "--vessel", f"{path}:Patrol", "--no-check", *QUICK, "--out", str(tmp_path)],
                           capsys)
    finally:
        sys.modules.pop("hull_cli_zero", None)
    line = line_of("        wn = math.sqrt(self.restoring / Ix) / 0.0", source)
    assert code == 2 and err == (f"rrs: error: ZeroDivisionError: float division by zero (raised at {path}, line "
                                 f"{line}, in matrices)")
    monkeypatch.setattr(run_command, "cmd_run", math.sqrt)
    with pytest.raises(TypeError):
        main(["run", "--controllers", "open", *QUICK, "--out", str(tmp_path)])


def test_failed_tasks_give_status_2_and_are_listed(hull, tmp_path, capsys):
    vessel, js = hull("wave gain shape"), tmp_path / "f.json"
    code, out, err = rrs(["run", "--vessel", vessel, "--no-check", "--controllers", "open", "--realisations", "2",
                          "--duration", "10", "--identification", "60", "--scheduler", "none", "--out", str(tmp_path),
                          "--json", str(js)], capsys)
    assert code == 2 and "Figures in" not in out and not js.exists()
    lines = err.splitlines()
    shape = ("ValueError: Patrol.wave_gain(rudder, speed, heading, omega) must return finite complex [Y, K, N] loads "
             "of shape (3, n) for the n = ")
    assert [x.startswith(f"rrs: a task failed (scenario A, realisation {i}): {shape}") for i, x in
            enumerate(lines[:2])] == [True, True]
    assert lines[2] == "rrs: error: 2 of 2 realisations failed (listed above); the results leave them out"
    # A user's own error inside the hull: one line with its file and line, checked or not.
    vessel = hull("math domain")
    path = vessel.rsplit(":", 1)[0]
    line = line_of("        wn = math.sqrt(-self.restoring / Ix)", open(path).read())
    code, _, err = rrs(["run", "--vessel", vessel, *QUICK], capsys)
    assert code == 2 and err == (f"rrs: error: --vessel {vessel} fails the loading checks at 15 kn: ValueError: math "
                                 f"domain error (raised at {path}, line {line}, in matrices); fix the hull, or sail it "
                                 "anyway with --no-check")
    # Unchecked, the same error stops the run where its settings are derived from the hull's linearisation.
    code, _, err = rrs(["run", "--vessel", vessel, "--no-check", *QUICK], capsys)
    assert code == 2 and err.splitlines() == [
        f"rrs: error: ValueError: math domain error (raised at {path}, line {line}, in matrices)"]
    code, _, err = rrs(["run", "--vessel", hull("constructor arguments"), *QUICK], capsys)
    assert code == 2 and err.endswith("Patrol() needs arguments (GM), but a hull is built with none: give each a "
                                      "default, or name a subclass that sets them")


# The CLI prints its warnings through Python's filters, which `-W ignore` or PYTHONWARNINGS may silence.
@pytest.mark.filterwarnings("default::UserWarning")
def test_studies_take_the_sea_and_speed_of_rrs_run_and_record_each_cells_seeds(hull, tmp_path, capsys):
    vessel, js = hull(), tmp_path / "h.json"
    code, out, err = rrs(["horizon-study", "--vessel", vessel, "--scenarios", "A", "--speed", "18", "--hs", "3",
                          "--period", "8", "--heading", "60", "--horizons", "2", *QUICK, "--out", str(tmp_path),
                          "--json", str(js), "--no-check"], capsys)
    assert code == 0
    assert err == ("rrs: warning: 1 realisation(s) per cell: a cell's mean is noise-dominated (the RHC can look worse "
                   "than the open loop); give --realisations 3 or more")
    data = json.loads(js.read_text())
    assert data["config"]["scenarios"] == ["18kn-60deg-Hs3-T8"] and data["config"]["no_check"] is True
    assert {r["scenario"] for r in data["runs"]} == {"18kn-60deg-Hs3-T8"} and "Case 18kn-60deg-Hs3-T8" in out
    code, out, err = rrs(["operability", "--vessel", vessel, "--speed", "18", "--heading", "90", "--hs", "2.5",
                          "--controllers", "open", "--realisations", "3", "--duration", "10", "--identification",
                          "60", "--scheduler", "none", "--out", str(tmp_path), "--json", str(js)], capsys)
    assert code == 0 and err == ""
    from rhc.studies.operability import cell_seed

    (cell,) = json.loads(js.read_text())["cells"]
    assert cell["speed_kn"] == 18 and cell["seeds"] == [cell_seed(0, 0, r) for r in range(3)]


def test_vessels_speaks_knots(hull, capsys):
    code, out, _ = rrs(["vessels"], capsys)
    assert code == 0 and "speeds [kn]" in out and f"{8.7456 / KNOT:.3g}" in out
    code, out, _ = rrs(["vessels", "--check", hull(), "--speed", "18"], capsys)
    assert code == 0 and out.startswith("patrol at 18 kn (9.26 m/s): every check passed")
    code, _, err = rrs(["vessels", "--check", hull(), "--speed", "25"], capsys)
    assert code == 2 and err == ("rrs: error: --speed 25 kn lies outside the patrol model's speed range 3.89-19.4 kn "
                                 "(2-10 m/s)")
    code, _, err = rrs(["vessels", "--check", hull(), "--speed", "3"], capsys)  # below the range too
    assert code == 2 and err.startswith("rrs: error: --speed 3 kn lies outside the patrol model's speed range")
    code, _, err = rrs(["vessels", "--check", hull("degrees")], capsys)
    assert code == 2 and "machinery()['max_angle'] (rad) is 33, expected in (0, 1.5708] rad" in err


def test_vessels_gives_each_speed_range_in_both_units_with_its_froude_numbers(hull, capsys):
    """Every built-in hull's row shows its speed range in kn (1 kn = 1852/3600 m/s, by hand); a hull's checks
    show its range in m/s and kn with the Froude numbers V / sqrt(g L) of both ends and its machinery in degrees
    as the file gives it (33 deg, 7 deg/s, 0.4 s); a speed outside the range
    is named in kn as given (a fraction included)."""
    import math

    from plant.hulls.interface import BUILT_IN, load_vessel

    kn = 1852 / 3600
    code, out, _ = rrs(["vessels"], capsys)
    assert code == 0
    for name in BUILT_IN:
        lo, hi = load_vessel(name)[0].speed_range
        (row,) = [line for line in out.splitlines() if line.startswith(f"{name} ")]
        assert f" {lo / kn:.3g}-{hi / kn:.3g}  " in row
    code, out, _ = rrs(["vessels", "--check", hull(), "--speed", "18"], capsys)
    fn = [v / math.sqrt(9.81 * 65.0) for v in (2.0, 10.0)]
    assert code == 0 and (f"  speed range 2-10 m/s ({2 / kn:.3g}-{10 / kn:.3g} kn), Froude number {fn[0]:.2f}-"
                          f"{fn[1]:.2f} at L = 65 m\n") in out
    assert "  steering machinery 33 deg, 7 deg/s, servo 0.4 s; MII counted at deck point" in out  # the file's
    code, _, err = rrs(["vessels", "--check", hull(), "--speed", "25.5"], capsys)
    assert code == 2 and err.startswith("rrs: error: --speed 25.5 kn lies outside the patrol model's speed range")


def test_a_study_at_several_speeds_checks_the_hull_at_each(hull, tmp_path, capsys, monkeypatch):
    """A hull that passes the loading checks at 10 kn and fails them above 6 m/s (11.7 kn) is refused for
    ``--speeds 10,15``, at 15 kn."""
    import plant.hulls.checks as checks

    real = checks.check_vessel

    def fails_fast(vessel, rudder=None, speed=None):
        if speed is not None and speed > 6.0:
            raise ValueError(f"check_vessel({vessel.name}, {speed:g} m/s): too fast for this test")
        return real(vessel, rudder, speed)

    monkeypatch.setattr(checks, "check_vessel", fails_fast)
    vessel = hull()
    code, out, err = rrs(["operability", "--speeds", "10,15", "--headings", "90", "--hs", "2.5", "--vessel", vessel,
                          *QUICK, "--out", str(tmp_path)], capsys)
    assert code == 2 and out == ""
    # (the error raised in this file is traced to it, as a user's own would be: "(raised at ..., line ...)")
    assert err.startswith(f"rrs: error: --vessel {vessel} fails the loading checks at 15 kn: ValueError: "
                          "check_vessel(patrol, 7.71667 m/s): too fast for this test (raised at ")


def test_speed_is_knots_at_the_cli_and_m_s_inside():
    """``--speed 12`` sails 12 x 1852 / 3600 = 6.1733 m/s; a hull's range is shown in both units."""
    from rhc.studies.cli import build_parser
    from rhc.studies.cli.options import _base_config

    args = build_parser().parse_args(["run", "--speed", "12"])
    assert _base_config(args).scenario.speed == pytest.approx(12 * 1852 / 3600, rel=1e-12)
    args = build_parser().parse_args(["run", "--speed", "18"])  # 9.26 m/s, beyond the naval vessel's 8.75
    want = r"--speed 18 kn lies outside the naval model's speed range 2.92-17 kn \(1.5-8.74556 m/s\)"
    with pytest.raises(ValueError, match=want):
        _base_config(args)


FERRY = Path(__file__).resolve().parent / "data" / "ferry120.py"


def test_comparators_a_directionally_unstable_hull_cannot_have_are_refused_by_name_or_left_out(capsys):
    """The newcomer's ferry (tests/data/ferry120.py) has a real pole at +0.0023 1/s in its rudder-to-roll plant at
    15 kn, where the thesis designs invert the plant's poles: asked for by --controllers, the three comparators
    are refused before anything runs, naming each and the pole; in the default list they are left out with a
    note (the open loop and the RHC sail on)."""
    from plant.hulls.interface import load_vessel
    from rhc.studies.cli.run import _designable
    from rhc.studies.experiment import CONTROLLERS, ExperimentConfig, comparator_design_error

    vessel, rudder = load_vessel(f"{FERRY}:Ferry120")
    config = ExperimentConfig(vessel=vessel, rudder=rudder)
    for name in ("cheap", "notch", "double-notch"):
        assert "directionally unstable" in comparator_design_error(name, config)
    assert comparator_design_error("cheap", ExperimentConfig()) is None
    code = main(["run", "--vessel", f"{FERRY}:Ferry120", "--controllers", "open,rhc,cheap,notch", "--realisations",
                 "1", "--duration", "10"])
    err = capsys.readouterr().err
    assert code == 2 and "cheap, notch cannot be designed on the ferry120 at 15 kn (plant must be stable" in err
    assert "0.0023" in err and "--controllers open,rhc" in err
    assert _designable(list(CONTROLLERS), config, ["run"]) == ["open", "rhc"]
    assert "rrs: note: cheap, notch, double-notch left out" in capsys.readouterr().err
