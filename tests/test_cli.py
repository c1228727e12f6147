"""The rrs command: a short real run end to end, the JSON layout, figures, and bad arguments."""

import json
import math
import re
import shlex
import sys
from dataclasses import replace

import numpy as np
import pytest

from plant.hulls import LinearHull
from plant.scenarios import SCENARIOS
from rhc.studies.cli import main
from rhc.studies.runner import RECORD_FIELDS


def test_rrs_run_writes_table_json_timeseries_and_figures(tmp_path, capsys):
    out, js, ts = tmp_path / "figs", tmp_path / "deep" / "runs.json", tmp_path / "ts"
    # Split as a shell splits it: strings made at run time, as sys.argv holds them (not the interned literals).
    argv = shlex.split(f"run --scenario a --controllers open,rhc,notch --realisations 2 --duration 30 "
                       f"--identification 100 --workers 1 --json {shlex.quote(str(js))} --out "
                       f"{shlex.quote(str(out))} --timeseries {shlex.quote(str(ts))} --disturbance load")
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "roll RMS" in text and "[deg]" in text and "rhc" in text and "notch" in text
    # The load model's settings, given on the command line, at the speed sailed.
    assert re.search(r"Settings from the hull's roll period \(\d+\.\d\d s at 15 kn\): horizon N = 10 \(2.5 s;", text)
    raw = js.read_text()
    assert "NaN" not in raw and "Infinity" not in raw  # strict JSON
    data = json.loads(raw)
    assert set(data) == {"config", "engine", "runs", "summary", "failures"}
    assert data["engine"] == "serial" and data["failures"] == []  # --workers 1 runs in this process
    cfg = data["config"]
    assert cfg["sea"] == {"name": "A", "hs_m": 2.5, "period_s": 7.5, "heading_deg": 90.0, "speed_kn": 15.0}
    assert cfg["command_line"] == ["rrs", *argv] and cfg["seed"] == 0 and cfg["duration_s"] == 30
    assert cfg["identification_s"] == 100 and cfg["disturbance_models"] == ["load"] and cfg["horizons"] == [10]
    assert cfg["package_version"]
    assert {r["controller"] for r in data["runs"]} == {"open", "rhc", "notch"}
    assert len(data["runs"]) == 6
    for r in data["runs"]:
        assert set(RECORD_FIELDS) <= set(r) and "realisation_seed" in r and "identification_stable" in r
    rhc = data["summary"]["A"]["rhc"]["load"]["10"]
    assert rhc["bound_violations"] == 0 and rhc["n"] == 2
    assert data["summary"]["A"]["notch"]["n"] == 2
    # What holds is stored: the rate never exceeds the machinery's 20 deg/s, not even by rounding.
    assert max(r["max_abs_rudder_rate_deg_s"] for r in data["runs"]) <= 20.0
    assert (out / "timeseries_rhc.png").stat().st_size > 10_000
    assert (out / "timeseries_notch.png").exists() and not (out / "timeseries_open.png").exists()
    assert (out / "reductions.png").exists() and (out / "roll_spectra.png").exists()
    csvs = sorted(p.name for p in ts.iterdir())
    assert len(csvs) == 6 and "A_r1_rhc-load-N10.csv" in csvs
    header = (ts / "A_r0_notch.csv").read_text().splitlines()[0]
    assert header == "t_s,roll_deg,roll_rate_deg_s,yaw_deg,rudder_command_deg,rudder_angle_deg"
    # Each column is what its header says: the command held over each 0.25 s period (two rows of the 0.125 s
    # grid), the rudder angle moving within it at no more than the machinery's 20 deg/s.
    t, command, angle = np.loadtxt(ts / "A_r0_rhc-load-N10.csv", delimiter=",", skiprows=1)[:, [0, 4, 5]].T
    assert np.allclose(np.diff(t), 0.125)
    assert np.array_equal(command[0:-1:2], command[1::2]) and np.ptp(command) > 1.0
    assert np.max(np.abs(np.diff(angle))) <= 20.0 * 0.125 + 1e-3 and np.any(angle[0:-1:2] != angle[1::2])
    # The angle follows the command through a 0.1 s servo: in the same unit, of the same size.
    assert 0.8 < np.max(np.abs(angle)) / np.max(np.abs(command)) <= 1.0 + 1e-9


@pytest.mark.parametrize("argv, option", [
    (["run", "--scenario", "Z"], "--scenario"),
    (["run", "--controllers", "rhc,lqg"], "--controllers"),
    (["run", "--horizon", "0"], "--horizon"),
    (["run", "--horizon", "100000"], "--horizon"),
    (["run", "--duration", "0.3"], "--duration"),
    (["run", "--identification", "1e9"], "--identification"),
    (["run", "--identification", "0.3"], "--identification"),
    (["run", "--identification", "5"], "--identification"),
    (["run", "--seed", "-1"], "--seed"),
    (["run", "--workers", "-2"], "--workers"),
    (["run", "--workers", "0"], "--workers"),
    (["run", "--realisations", "x"], "--realisations"),
    (["horizon-study", "--horizons", "0,1"], "--horizons"),
    (["horizon-study", "--horizons", "1,x"], "--horizons"),
    (["run", "--disturbance", "slides,load"], "--disturbance"),
    (["run", "--out", __file__], "--out"),  # a file that exists wherever the tests run
    (["run", "--json", "tests"], "--json"),
    (["run", "--out", "/proc/rrs-cannot-write"], "--out"),
    (["frobnicate"], "invalid choice"),
    (["run", "--speed", "0"], "speed"),
    (["run", "--speed", "25"], "speed"),
    (["run", "--heading", "200"], "heading"),
    (["run", "--hs", "-1"], "--hs"),
    (["run", "--scheduler", "udp://x"], "--scheduler"),
    (["run", "--scheduler", "tcp://host"], "--scheduler"),
    (["operability", "--headings", "0:180:0"], "--headings"),
    (["operability", "--speeds", "10,x"], "--speeds"),
    (["operability", "--speeds", "0,10"], "speed"),
    (["operability", "--speeds", "25,10"], "--speeds 25 kn lies outside the naval model's speed range"),
    (["operability", "--headings", "0,90", "--heading-weights", "1"], "--heading-weights"),
    (["run", "--heading-limit", "0"], "--heading-limit"),
    (["run", "--heading-limit", "5", "--heading-margin", "-1"], "--heading-margin"),
    (["run", "--heading-limit", "120"], "--heading-limit"),
    (["run", "--heading-limit", "90.5"], "--heading-limit: must be at most 90 deg, got 90.5"),
    (["run", "--rudder-area", "20000"], "rudder area / (L T) is 168.848, expected at most 0.25"),
    (["run", "--heading-limit", "0.087"], "a heading limit below 1 deg looks like radians; give degrees (0.087 rad "
                                          "would be 4.98 deg)"),
    (["run", "--heading-limit", "0.999"], "a heading limit below 1 deg looks like radians; give degrees (0.999 rad "
                                          "would be 57.2 deg)"),
    (["run", "--change-to", "C"], "--change-to"),
    (["run", "--change-to", "X", "--change-at", "100"], "--change-to"),
    (["run", "--change-to", "C", "--change-at", "400"], "--change-at"),
    (["run", "--no-reidentify"], "--no-reidentify"),
    (["run", "--preview", "sonar"], "--preview"),
    (["run", "--preview", "surrogate", "--preview-correlation", "1.2"], "--preview-correlation"),
    (["run", "--preview", "radar", "--preview-range", "1000,200"], "--preview-range"),
    (["run", "--preview", "radar", "--preview-noise", "0"], "--preview-noise"),
])
def test_bad_arguments_give_one_line_naming_the_option_and_exit_2(argv, option, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("rrs: error:") and "\n" not in err and option in err


@pytest.mark.parametrize("argv, says", [
    (["run", "--horizon", "0"], "must be in 1..200, got 0"),
    (["run", "--realisations", "0"], "must be in 1..1000, got 0"),
    (["run", "--seed", "-1"], "must be >= 0, got -1"),
])
def test_a_whole_number_out_of_range_is_told_its_range(argv, says, capsys):
    with pytest.raises(SystemExit):
        main(argv)
    assert says in capsys.readouterr().err


def test_version_and_help(capsys):
    for argv in (["--version"], ["--help"], ["run", "--help"]):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "rudder-rhc" in out and "rrs run" in out and "double-notch" in out and "quartering" in out
    assert "(default: 5)" in out  # defaults are shown


@pytest.mark.parametrize("prog", ["aa_bench.py", "zz_bench.py"])
def test_a_script_wrapping_a_subcommand_shows_its_own_name_and_rrs_its_subcommands(prog):
    """``build_parser(prog)``: a benchmark script (any name, sorting before or after "rrs") names each
    subcommand's usage by its own name; ``rrs`` names them ``rrs run`` and so on."""
    from rhc.studies.cli import build_parser

    assert {name: p.prog for name, p in build_parser(prog).commands.items()} == dict.fromkeys(
        ("run", "horizon-study", "compare", "operability", "vessels", "export"), prog)
    assert build_parser().commands["horizon-study"].prog == "rrs horizon-study"


def test_bare_options_mean_run(tmp_path, capsys):
    assert main(["--realisations", "1", "--duration", "10", "--identification", "60", "--controllers", "open",
                 "--workers", "1", "--out", str(tmp_path)]) == 0
    assert "Scenario A" in capsys.readouterr().out


def test_strict_json_has_null_for_missing_values(tmp_path):
    js = tmp_path / "b.json"
    # Case B at Hs 2.5 m has no MII in the open loop: the reduction does not exist and is null.
    assert main(["run", "--scenario", "B", "--controllers", "rhc", "--realisations", "1", "--duration", "30",
                 "--identification", "60", "--workers", "1", "--json", str(js), "--out", str(tmp_path)]) == 0
    data = json.loads(js.read_text())
    rhc = [r for r in data["runs"] if r["controller"] == "rhc"][0]
    assert rhc["mii_reduction_pct"] is None
    assert not any(isinstance(v, float) and not math.isfinite(v) for v in rhc.values())


def test_any_sea_on_the_command_line(tmp_path, capsys):
    js = tmp_path / "s.json"
    assert main(["run", "--hs", "3", "--period", "8.5", "--heading", "60", "--speed", "12", "--controllers", "rhc",
                 "--realisations", "1", "--duration", "30", "--identification", "60", "--workers", "1",
                 "--json", str(js), "--out", str(tmp_path)]) == 0
    assert "Hs 3 m, T1 8.5 s, heading 60 deg, 12 kn" in capsys.readouterr().out
    sea = json.loads(js.read_text())["config"]["sea"]
    assert sea["hs_m"] == 3 and sea["period_s"] == 8.5 and sea["heading_deg"] == 60
    assert sea["speed_kn"] == 12


def test_rrs_operability_writes_cells_and_operability(tmp_path, capsys):
    """Six cells of the polar with the criteria given on the command line (each a different number, so that
    one taken for another shows): the criteria printed by name, and each cell operable exactly when its roll,
    lateral acceleration and MII meet them, recomputed here. The RHC's bound violations are its cells' alone
    (the cheap-control comparator's clipped commands, which it has here, are not the RHC's)."""
    js = tmp_path / "op.json"
    assert main(["operability", "--speeds", "12", "--headings", "0:180:90", "--hs", "2.5", "--controllers",
                 "open,rhc,cheap", "--realisations", "1", "--duration", "30", "--identification", "60",
                 "--roll-limit", "3", "--lateral-acc-limit", "0.05", "--mii-limit", "2",
                 "--scheduler", "none", "--json", str(js), "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "Criteria (NATO STANAG 4154, general): roll 3 deg RMS, lateral acceleration 0.05 g RMS, MII 2/min" in out
    data = json.loads(js.read_text())
    violations = {name: sum(c["bound_violations"] for c in data["cells"] if c["controller"] == name)
                  for name in ("rhc", "cheap")}
    assert violations["cheap"] > 0 and f"RHC bound violations over all cells: {violations['rhc']}\n" in out
    data["cells"] = [c for c in data["cells"] if c["controller"] != "cheap"]
    for c in data["cells"]:
        assert c["operable"] == (c["roll_rms_deg"] <= 3 and c["lateral_acc_rms_g"] <= 0.05 and c["mii_per_min"] <= 2)
    assert data["engine"] == "serial" and data["failures"] == []
    assert len(data["cells"]) == 6
    keys = {"speed_kn", "heading_deg", "hs_m", "period_s", "controller", "roll_rms_deg", "mii_per_min",
            "lateral_acc_rms_g", "yaw_rms_deg", "operable"}
    assert all(keys <= set(c) for c in data["cells"])
    # Operability is the share of operable cells, recomputed here from the cells.
    for name in ("open", "rhc"):
        ok = [c["operable"] for c in data["cells"] if c["controller"] == name]
        assert data["operability_pct"][name] == pytest.approx(100 * sum(ok) / len(ok))
    assert (tmp_path / "operability_polar.png").stat().st_size > 10_000


def test_heading_limit_and_sea_change_on_the_command_line(tmp_path, capsys):
    js = tmp_path / "c.json"
    assert main(["run", "--scenario", "A", "--change-to", "C", "--change-at", "100", "--duration", "200",
                 "--identification", "60", "--heading-limit", "5", "--controllers", "rhc", "--realisations", "1",
                 "--workers", "1", "--json", str(js), "--out", str(tmp_path), "--timeseries", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "soft heading limit 5 deg" in out and "max |psi|" in out
    # The after-change line: over the 100 s from the change to the end (shorter than the 200 s window), the
    # re-identification told for the RHC alone; no preview line without a preview; a wall time of this run.
    after_line = next(line for line in out.splitlines() if line.startswith("After the change to C at 100 s"))
    assert "roll RMS reduction over the last 100 s: open 0.0 %; rhc " in after_line
    assert after_line.count("re-identified") == 1 and after_line.index("re-identified") > after_line.index("rhc ")
    assert "RHC wave preview" not in out
    wall = float(re.search(r"; ([0-9.]+) s wall", out).group(1))
    assert 0 < wall < 600
    data = json.loads(js.read_text())
    cfg = data["config"]
    assert cfg["heading_limit_deg"] == 5 and cfg["change_to"] == "C" and cfg["change_at_s"] == 100
    assert cfg["reidentify"] is True and cfg["heading_margin"] == 0.5
    # With a heading limit the default horizon is HEADING_HORIZON, unless --horizon says otherwise.
    assert "RHC horizon N = 30" in out and {r["horizon"] for r in data["runs"] if r["controller"] == "rhc"} == {30}
    # The after-change figures, recomputed from the time series: roll RMS from the change (60 + 100 s) to the
    # end, against the open loop's over the same window; the peak heading deviation over the whole run.
    series = {name: np.loadtxt(tmp_path / f"A_r0_{label}.csv", delimiter=",", skiprows=1)
              for name, label in (("open", "open"), ("rhc", "rhc-load-N30"))}
    after = {name: np.sqrt(np.mean(s[s[:, 0] >= 160.0 - 1e-9, 1] ** 2)) for name, s in series.items()}
    rhc = [r for r in data["runs"] if r["controller"] == "rhc"][0]
    assert rhc["roll_rms_reduction_after_change_pct"] == pytest.approx(100 * (1 - after["rhc"] / after["open"]),
                                                                      abs=0.01)
    assert rhc["max_abs_heading_deviation_deg"] == pytest.approx(np.abs(series["rhc"][:, 3]).max(), rel=1e-4)
    # A switch time is reported exactly when there was a switch after the change, within the window after it.
    t_switch = rhc["reidentification_time_s"]
    assert rhc["reidentifications"] >= (t_switch is not None) and (t_switch is None or 0 <= t_switch <= 100)


def test_preview_on_the_command_line_records_its_correlation(tmp_path, capsys):
    """The surrogate's measured correlation at each lead is what it was built with (its algebra: rho), and a
    sea change with the exact preview re-identifies as without one."""
    js = tmp_path / "p.json"
    assert main(["run", "--scenario", "A", "--preview", "surrogate", "--preview-correlation", "0.85", "--horizon",
                 "40", "--duration", "120", "--identification", "60", "--controllers", "rhc", "--realisations", "1",
                 "--workers", "1", "--json", str(js), "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "RHC wave preview: surrogate, correlation 0.85" in out
    data = json.loads(js.read_text())
    assert data["config"]["preview"] == "surrogate" and data["config"]["preview_correlation"] == 0.85
    rhc = [r for r in data["runs"] if r["controller"] == "rhc"][0]
    assert rhc["preview"] == "surrogate" and rhc["bound_violations"] == 0
    for lead in ("1", "2.5", "5", "10"):
        assert rhc[f"preview_correlation_{lead}s"] == pytest.approx(0.85, abs=0.08)
    assert main(["run", "--scenario", "A", "--change-to", "C", "--change-at", "100", "--duration", "200",
                 "--identification", "60", "--preview", "exact", "--controllers", "rhc", "--realisations", "1",
                 "--workers", "1", "--json", str(js), "--out", str(tmp_path)]) == 0
    rhc = [r for r in json.loads(js.read_text())["runs"] if r["controller"] == "rhc"][0]
    assert rhc["preview_correlation_5s"] == pytest.approx(1.0, abs=1e-9) and rhc["bound_violations"] == 0
    assert rhc["reidentifications"] is not None


@pytest.mark.parametrize("given, hs, t1, peak", [
    (["--hs", "5"], 5.0, None, 24.0), (["--heading", "60"], None, None, 24.0), (["--speed", "12"], None, None, 24.0),
    (["--period", "12"], None, 12.0, 1.2958 * 12.0), (["--period", "12", "--hs", "5"], 5.0, 12.0, 1.2958 * 12.0)])
def test_a_sea_override_keeps_the_named_scenarios_spectrum(given, hs, t1, peak):
    """--hs, --heading or --speed over the container's JONSWAP swell S1 keep its spectrum, peak enhancement and
    24 s peak period; --period gives a new T1, whose peak period is then the ITTC one, 1.2958 T1 (S1's would
    be stale): the sea's spectrum peaks there (its argmax on a 1e-4 rad/s grid)."""
    from rhc.studies.cli import build_parser
    from rhc.studies.cli.options import _sailing

    args = build_parser().parse_args(["run", "--vessel", "container", "--scenario", "S1", *given])
    sc = _sailing(args)
    s1 = SCENARIOS["S1"].sea
    assert (sc.sea.spectrum, sc.sea.gamma) == ("jonswap", s1.gamma)
    assert (sc.sea.hs, sc.sea.t1) == (hs or s1.hs, t1 or s1.t1)
    w = np.arange(0.05, 1.5, 1e-4)
    assert w[np.argmax(sc.sea.density(w))] == pytest.approx(2 * np.pi / peak, abs=2e-4)
    assert sc.vessel == "container"
    assert sc.speed == pytest.approx(12 * 0.5144444 if "--speed" in given else SCENARIOS["S1"].speed)


def test_a_sea_change_keeps_the_runs_speed(tmp_path):
    """--change-to takes the named scenario's sea, not its speed: the container's S1 (7 m/s) can meet S2's sea
    (whose scenario sails at 9 m/s), and case A at 10 kn case C's."""
    js = tmp_path / "c.json"
    assert main(["run", "--scenario", "A", "--speed", "10", "--change-to", "C", "--change-at", "50",
                 "--duration", "100", "--identification", "60", "--controllers", "open", "--realisations", "1",
                 "--workers", "1", "--json", str(js), "--out", str(tmp_path)]) == 0
    cfg = json.loads(js.read_text())["config"]
    assert cfg["change_to"] == "C" and cfg["change_at_s"] == 50


def test_rrs_export_writes_an_fmu_and_says_what_it_exported(tmp_path, capsys):
    from rhc.export import find_compiler

    if find_compiler() is None:
        pytest.skip("no C compiler found (cc, gcc or clang; or CC)")
    pytest.importorskip("fmpy", reason="the FMU is built with FMI 2.0's headers from fmpy (pip install '.[fmu]')")
    from fmpy import read_model_description

    fmu, c_dir = tmp_path / "rrs.fmu", tmp_path / "c"
    assert main(["export", "--fmu", str(fmu), "--c-dir", str(c_dir), "--identification", "100"]) == 0
    text = capsys.readouterr().out
    assert "horizon N = 10, solver osqp" in text and "25 deg and 20 deg/s" in text and str(fmu) in text
    md = read_model_description(str(fmu))
    names = {v.name for v in md.modelVariables}
    assert {"p", "r", "phi", "psi", "psi_ref", "u_prev", "rudder_command", "measurement_valid"} <= names
    assert (c_dir / "rrs_controller.c").is_file() and (c_dir / "librrs_controller.so").is_file()
    assert main(["export", "--fmu", str(tmp_path)]) == 2  # a folder is not an FMU file
    # From the ship's own log (here realisation 0's open-loop record, as a logger writes it).
    from rhc.studies.experiment import ExperimentConfig, Realisation

    ident = Realisation(ExperimentConfig(identification_time=100.0), 0).ident
    log = tmp_path / "log.csv"
    log.write_text("p,r,phi,psi,u\n" + "".join(",".join(repr(float(v)) for v in (*y, u)) + "\n"
                                               for y, u in zip(ident.y, ident.command, strict=True)))
    assert main(["export", "--fmu", str(tmp_path / "log.fmu"), "--record", str(log), "--speed", "15"]) == 0
    assert f"identified on the log {log}, 400 rows = 100 s (load disturbance model)" in capsys.readouterr().out
    assert main(["export", "--fmu", str(tmp_path / "x.fmu"), "--record", str(tmp_path / "none.csv"),
                 "--speed", "15"]) == 2
    # A log's speed is the log's: without --speed the scenario's 15 kn would be taken for it silently.
    assert main(["export", "--fmu", str(tmp_path / "x.fmu"), "--record", str(log)]) == 2
    assert "--record needs --speed: the speed in kn the log was logged at" in capsys.readouterr().err
    assert not (tmp_path / "x.fmu").exists()


def test_export_says_what_building_an_fmu_lacks_before_any_work(tmp_path, capsys, monkeypatch):
    """Without fmpy (FMI 2.0's headers) or a C compiler, rrs export stops at once with one line naming what to
    install, exit status 2: no realisation is simulated and no file written."""
    import sys

    from rhc.export import fmu
    from rhc.studies.experiment import Realisation

    monkeypatch.setattr(Realisation, "__init__", lambda *a, **k: pytest.fail("work done before the check"))
    monkeypatch.setitem(sys.modules, "fmpy", None)  # an import of fmpy now fails
    assert main(["export", "--fmu", str(tmp_path / "x.fmu")]) == 2
    err = capsys.readouterr().err
    assert err == 'rrs: error: building an FMU needs FMI 2.0\'s headers, which come with fmpy: pip install ".[fmu]"\n'
    monkeypatch.undo()
    monkeypatch.setattr(Realisation, "__init__", lambda *a, **k: pytest.fail("work done before the check"))
    monkeypatch.setattr(fmu, "find_compiler", lambda: None)
    assert main(["export", "--fmu", str(tmp_path / "x.fmu")]) == 2
    assert "rrs: error: building an FMU needs a C compiler (set CC or install one of cc, gcc, clang)" in \
        capsys.readouterr().err
    assert not (tmp_path / "x.fmu").exists()


@pytest.mark.parametrize("platform, maxsize", [("darwin", 2**63 - 1), ("win32", 2**63 - 1), ("linux", 2**31 - 1)])
def test_an_fmu_is_built_on_64_bit_linux_only(monkeypatch, platform, maxsize):
    """``check_fmu_tools``: another system on 64 bits, or Linux on 32, is refused (the FMU's one binary is
    linux64), before fmpy or a compiler is looked for."""
    from rhc.export import fmu

    monkeypatch.setattr(fmu.sys, "platform", platform)
    monkeypatch.setattr(fmu.sys, "maxsize", maxsize)
    with pytest.raises(RuntimeError, match="rhc.export builds the FMU's linux64 binary only"):
        fmu.check_fmu_tools()


def test_an_mii_reduction_on_a_handful_of_open_loop_interruptions_is_flagged():
    """1 interruption a minute over 2 x 150 s is 5 of them (flagged, fewer than 10); 4 a minute is 20 (not);
    no MII measured, no note."""
    from rhc.studies.cli.run import FEW_INTERRUPTIONS, _few_interruptions

    assert FEW_INTERRUPTIONS == 10
    assert " ".join(_few_interruptions({"open": {"mii_per_min": 1.0, "n": 2}}, 150.0).split()) == (
        "MII red rests on 5 open-loop interruption(s) in 2 x 150 s: too few to compare controllers by (more "
        "--realisations or a longer --duration)")
    assert _few_interruptions({"open": {"mii_per_min": 4.0, "n": 2}}, 150.0) is None
    assert _few_interruptions({"open": {"mii_per_min": None, "n": 2}}, 150.0) is None


def test_a_heading_far_off_the_set_course_is_warned_of_naming_the_rows():
    """Beyond 20 deg off the set course the fixed-heading wave loads no longer stand for the sea met."""
    from rhc.studies.cli.run import HEADING_WANDER_DEG, _heading_wander

    assert HEADING_WANDER_DEG == 20.0
    summary = {"open": {"max_abs_heading_deviation_deg": 3.7}, "rhc": {"max_abs_heading_deviation_deg": 55.2},
               "notch": {"max_abs_heading_deviation_deg": 20.0}, "cheap": {"max_abs_heading_deviation_deg": None}}
    text = " ".join(_heading_wander(summary, ["open", "rhc", "notch", "cheap"]).split())
    assert text.startswith("Warning: the heading left the set course by more than 20 deg (max |psi|: rhc 55 deg).")
    assert text.endswith("--heading-limit (e.g. 5) keeps the course")
    assert _heading_wander(summary, ["open", "notch", "cheap"]) is None


def test_a_sea_change_may_come_a_quarter_second_into_the_window_not_sooner():
    """``--change-at``: the documented window minimum is one control period (0.25 s)."""
    from rhc.studies.cli import build_parser

    parser = build_parser()
    assert parser.parse_args(["run", "--change-to", "B", "--change-at", "0.25"]).change_at == 0.25
    assert parser.parse_args(["run", "--change-to", "B", "--change-at", "0.5"]).change_at == 0.5
    for early in ("0.1", "0", "-0.25"):
        with pytest.raises(SystemExit):
            parser.parse_args(["run", "--change-to", "B", "--change-at", early])
    # Scenario names in any case, as --scenario takes them; one disturbance model per run.
    assert parser.parse_args(["run", "--change-to", "c", "--change-at", "10"]).change_to == "C"
    assert parser.parse_args(["run", "--disturbance", "slides"]).disturbance == ["slides"]
    with pytest.raises(SystemExit):
        parser.parse_args(["run", "--disturbance", "load,slides"])


def test_a_failed_first_realisation_leaves_the_table_bound_and_cheap_limit_of_the_others(tmp_path, capsys,
                                                                                         monkeypatch):
    """Realisation 0 raises: exit status 2 naming it; the table, the clairvoyant-bound line (narrow table) and
    the cheap-control limit (thesis eq. 5.8, computed after the runs as realisation 0 did not come back) are
    still printed from realisation 1, and the reductions figure gets the stabilisers only, not the open loop."""
    from rhc.studies import figures, runner

    real_task = runner._realisation_task

    def task(args):
        if args[2] == 0:
            raise RuntimeError("sensor log corrupt")
        return real_task(args)

    bars = {}
    monkeypatch.setattr(runner, "_realisation_task", task)
    monkeypatch.setattr(figures, "reductions_bar", lambda summary, path, title: bars.update(summary))
    argv = ["run", "--scenario", "A", "--controllers", "open,rhc,notch", "--realisations", "2", "--duration", "10",
            "--identification", "60", "--workers", "1", "--bound", "--out", str(tmp_path)]
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert "1 of 2 realisations failed" in err and "sensor log corrupt" in err
    assert re.search(r"^Clairvoyant bound \(exact loads, both rudder bounds\): \d+\.\d % roll RMS", out, re.M)
    limit = runner.scenario_bound("A")
    assert f"Cheap-control limit (thesis eq. 5.8, unlimited rudder): roll RMS reduction <= {limit:.1f} %" in out
    assert "Slides, case A on their vessel: 55-60 % roll RMS and 80-90 % MII reduction" in out
    assert sorted(bars) == ["notch", "rhc"]
    assert not list(tmp_path.glob("timeseries_*.png"))  # the time series drawn are realisation 0's, and it failed


@pytest.mark.parametrize("failed", [None, 0])
def test_the_wide_table_carries_the_bound_and_an_undefined_cheap_limit_says_why(failed, tmp_path, capsys,
                                                                               monkeypatch):
    """With ``--wide`` the bound is a column, not a line under the table; a sea where eq. 5.8 is not defined
    (its refusal a ValueError) is said so with the reason, whether realisation 0 came back (the limit is found
    beside it) or not (after the runs); the slides' case A figures are not printed for B."""
    from rhc.studies import runner
    from rhc.studies.cli import run as run_cli

    def undefined(*args):
        raise ValueError("the rudder-to-roll response has no right-half-plane zero")

    real_task = runner._realisation_task

    def task(args):
        if args[2] == failed:
            raise RuntimeError("sensor log corrupt")
        return real_task(args)

    monkeypatch.setattr(run_cli, "scenario_bound", undefined)
    monkeypatch.setattr(runner, "_realisation_task", task)
    argv = ["run", "--scenario", "B", "--controllers", "open,rhc", "--realisations", "2", "--duration", "10",
            "--identification", "60", "--workers", "1", "--bound", "--wide", "--out", str(tmp_path)]
    assert main(argv) == (0 if failed is None else 2)
    # Realisation 0's time series are drawn when it came back (they are its, not the last one's).
    assert (tmp_path / "timeseries_rhc.png").exists() == (failed is None)
    out = capsys.readouterr().out
    assert "bound" in out.splitlines()[1] and "Clairvoyant bound" not in out
    assert ("Cheap-control limit (thesis eq. 5.8): not defined here (the rudder-to-roll response has no "
            "right-half-plane zero)") in out
    assert "Slides" not in out


def test_the_listed_hull_facts_are_the_hulls_in_si_with_degrees_at_the_edge():
    """``vessel_parameters`` (``rrs vessels``, every JSON's config): the naval vessel's machinery as the thesis
    gives it (25 deg, 20 deg/s), its GM, and a roll period from the roll mode's eigenvalue of its linearisation."""
    from plant.hulls.interface import load_vessel
    from plant.hulls.linearize import linear_matrices
    from rhc.studies.cli.options import vessel_parameters

    vessel, rudder = load_vessel("naval")
    p = vessel_parameters(vessel, rudder, 7.7)
    assert p["max_rudder_deg"] == pytest.approx(25.0, abs=1e-12)
    assert p["max_rudder_rate_deg_s"] == pytest.approx(20.0, abs=1e-12)
    assert p["GM_m"] == vessel.GM == 1.1 and p["displacement_m3"] == vessel.displacement
    A, _ = linear_matrices(vessel, rudder, 7.7)
    ev = np.linalg.eigvals(A[:4, :4])
    roll = ev[np.abs(ev.imag) > 1e-6][0]
    assert p["roll_period_s"] == pytest.approx(2 * math.pi / abs(roll), rel=1e-9)


def test_the_config_block_records_only_the_preview_settings_its_kind_uses():
    from dataclasses import replace

    from rhc.studies.cli.options import _preview_block
    from rhc.studies.experiment import ExperimentConfig

    base = ExperimentConfig()
    surrogate = _preview_block(replace(base, preview="surrogate", preview_correlation=0.8))
    assert surrogate["preview_correlation"] == 0.8 and surrogate["preview_noise"] is None
    assert surrogate["preview_range_m"] is None and surrogate["preview_window_s"] == base.preview_window
    radar = _preview_block(replace(base, preview="radar", preview_noise=0.2))
    assert radar["preview_correlation"] is None and radar["preview_noise"] == 0.2
    assert radar["preview_range_m"] == list(base.preview_range)
    assert set(_preview_block(base).values()) == {"none", None}


def test_a_hulls_own_scenarios_are_its_studies_default():
    """``horizon-study`` and ``compare`` without ``--scenarios`` take every scenario chosen for the hull but the
    moderate M: the container ship's are S1 and S2 (``plant.scenarios``), the naval vessel's A, B and C."""
    from rhc.studies.cli import build_parser
    from rhc.studies.cli.options import _scenario_names

    parser = build_parser()
    # The names as a shell gives them (made at run time, not interned literals).
    assert _scenario_names(parser.parse_args(shlex.split("horizon-study --vessel container"))) == ["S1", "S2"]
    assert _scenario_names(parser.parse_args(shlex.split("compare --vessel naval"))) == ["A", "B", "C"]


@pytest.mark.parametrize("argv, field, want", [
    ("horizon-study", "scenarios", ["A", "B", "C"]),
    ("horizon-study --scenarios b", "scenarios", ["B"]),
    ("compare --vessel container", "scenarios", ["S1", "S2"]),
    ("run", "scenario", "A"),
    ("run --vessel container", "scenario", "S1"),
    ("run --scenario c", "scenario", "C"),
])
def test_each_subcommand_is_handed_the_scenarios_asked_for_or_its_hulls(argv, field, want, monkeypatch, tmp_path):
    """What ``main`` hands a subcommand: the scenarios given (in any case), else the hull's (its first one for
    ``rrs run``, every one but the moderate M for the studies)."""
    from rhc.studies.cli import compare, horizon_study, run

    monkeypatch.chdir(tmp_path)  # the default output folder is made before the subcommand runs
    handed = []
    for module, name in ((run, "cmd_run"), (horizon_study, "cmd_horizon_study"), (compare, "cmd_compare")):
        monkeypatch.setattr(module, name, lambda args, argv: handed.append(getattr(args, field)) or 0)
    assert main(shlex.split(argv)) == 0 and handed == [want]


def test_rudder_limits_up_to_the_machinerys_own_in_degrees():
    """The naval vessel's own 25 deg, 20 deg/s are accepted as given; a hair beyond, or a rate in rad/s, is not."""
    from rhc.studies.cli import build_parser
    from rhc.studies.cli.options import _base_config

    parser = build_parser()
    cfg = _base_config(parser.parse_args(["run", "--rudder-limits", "25,20"]))
    assert cfg.u_max == pytest.approx(25 * math.pi / 180, rel=1e-12) and cfg.rate == pytest.approx(
        20 * math.pi / 180, rel=1e-12)
    for beyond in ("25,20.001", "25.001,20"):
        with pytest.raises(ValueError, match=f"--rudder-limits {beyond}: beyond the naval steering machinery's "
                                             r"own 25,20 \(deg, deg/s\)"):
            _base_config(parser.parse_args(["run", "--rudder-limits", beyond]))

@pytest.mark.parametrize("argv, says", [
    (["run", "--rudder-limits", "25,0.35"], "a rate below 1 deg/s looks like radians"),
    (["run", "--vessel", "plant.hulls.naval:"], "or give module:Class"),
    (["run", "--vessel", ":NavalVessel"], "or give module:Class"),
])
def test_a_rate_in_radians_or_a_half_named_vessel_is_refused_by_the_parser(argv, says, capsys):
    with pytest.raises(SystemExit):
        main(argv)
    assert says in capsys.readouterr().err


@pytest.mark.parametrize("argv, option", [
    ("run --real 1", "--real"),
    ("run --rudder-lim 20,15", "--rudder-lim"),
    ("compare --scen A", "--scen"),
    ("export --fmu x.fmu --rec log.csv", "--rec"),
])
def test_an_abbreviated_option_is_refused_not_taken_for_the_one_it_begins(argv, option, capsys):
    """Options go by their full names: an abbreviation would mean another option once one with the same prefix
    is added."""
    with pytest.raises(SystemExit) as exc:
        main(shlex.split(argv))
    assert exc.value.code == 2
    assert f"rrs: error: unrecognized arguments: {option}" in capsys.readouterr().err


@pytest.mark.parametrize("argv, says, parsed", [
    ("run --controllers open rhc", "rhc (--controllers takes one value; a list is comma-separated, as in "
                                   "--controllers open,rhc)", ("run", "controllers", ["open", "rhc"])),
    ("run --seed 1 --controllers open rhc", "rhc (--controllers takes one value; a list is comma-separated, as in "
                                            "--controllers open,rhc)", ("run", "controllers", ["open", "rhc"])),
    ("--controllers=open rhc cheap", "rhc cheap (--controllers takes one value; a list is comma-separated, as in "
                                     "--controllers open,rhc,cheap)", ("run", "controllers", ["open", "rhc", "cheap"])),
    ("horizon-study --horizons 5 10", "10 (--horizons takes one value; a list is comma-separated, as in "
                                      "--horizons 5,10)", ("horizon-study", "horizons", [5, 10])),
    ("operability --speeds 5 10", "10 (--speeds takes one value; a list is comma-separated, as in --speeds 5,10)",
     ("operability", "speeds", [5.0, 10.0])),
    ("run --horizon 10 20", "20 (--horizon takes one value)", None),
    ("run --bound x", "x", None),
    ("run --bound --no-yaw-load x", "x", None),
    ("run x --bound", "x", None),
])
def test_words_after_an_options_value_are_told_the_option_takes_one_value(argv, says, parsed, capsys):
    """A list option's words given space-separated: the error names the option and the comma list it means, and
    that comma list parses to those words; a word after a flag or a one-number option is refused plainly."""
    from rhc.studies.cli import build_parser

    with pytest.raises(SystemExit) as exc:
        main(shlex.split(argv))
    assert exc.value.code == 2
    assert capsys.readouterr().err.strip() == f"rrs: error: unrecognized arguments: {says}"
    if parsed is not None:
        command, field, value = parsed
        meant = says[says.index(" as in ") + len(" as in "):-1].split(" ")
        assert getattr(build_parser().parse_args([command, *meant]), field) == value


def test_without_arguments_main_reads_the_command_line_after_the_programs_name(monkeypatch, capsys):
    """``main()`` parses ``sys.argv[1:]``: ``rrs export --help`` prints the export subcommand's help."""
    monkeypatch.setattr(sys, "argv", ["rrs", "export", "--help"])
    with pytest.raises(SystemExit) as exc:
        main()
    assert exc.value.code == 0 and capsys.readouterr().out.startswith("usage: rrs export")


def test_the_parsers_boundaries_and_engine_choice():
    """A heading limit or rudder angle of 1 deg and more is degrees (below, radians are refused); headings
    START:STOP:STEP include STOP; one local worker runs in this process, the default on a local cluster."""
    from rhc.studies.cli import build_parser
    from rhc.studies.cli.options import _engine, _headings

    parser = build_parser()
    for limit in ("1", "1.5"):
        assert parser.parse_args(["run", "--heading-limit", limit]).heading_limit == float(limit)
    assert parser.parse_args(["run", "--rudder-limits", "1.5,1"]).rudder_limits == (1.5, 1.0)
    assert _headings("0:180:60") == [0.0, 60.0, 120.0, 180.0] and _headings("0:180:90") == [0.0, 90.0, 180.0]
    assert _headings("90,0,90") == [0.0, 90.0]
    assert _engine(parser.parse_args(["run"])).name == "dask.distributed"
    assert _engine(parser.parse_args(["run", "--workers", "1"])).name == "serial"
    assert _engine(parser.parse_args(["run", "--workers", "1", "--scheduler", "tcp://host:8786"])).scheduler == (
        "tcp://host:8786")


def test_a_sea_that_hardly_rolls_the_ship_is_said_so():
    from rhc.studies.cli.run import LITTLE_ROLL_DEG, _little_roll

    assert LITTLE_ROLL_DEG == 0.2
    text = " ".join(_little_roll({"open": {"roll_rms_deg": 0.012}, "rhc": {"roll_rms_deg": 0.018}}).split())
    assert text.startswith("The open loop rolls 0.012 deg RMS, below 0.2 deg: this sea hardly rolls the ship")
    assert _little_roll({"open": {"roll_rms_deg": 0.2}}) is None and _little_roll({"rhc": {}}) is None


def test_the_windows_end_is_accepted_and_help_states_each_default_once(capsys):
    """``--duration`` takes the documented longest window itself; an option whose help states its default is
    not given a second ``(default: ...)``."""
    from rhc.studies.cli import build_parser
    from rhc.studies.experiment import WINDOW_MAX

    parser = build_parser()
    assert parser.parse_args(["run", "--duration", f"{WINDOW_MAX:g}"]).duration == WINDOW_MAX
    with pytest.raises(SystemExit):
        parser.parse_args(["run", "--duration", f"{WINDOW_MAX + 0.25:g}"])
    capsys.readouterr()
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "standard deviations of the j-step heading forecast (default 0.5) --heading-constraint" in text


def test_the_option_parsers_edges_and_the_config_block_of_a_command_without_bound(capsys):
    """A 90 deg heading limit is the documented top, as a preview correlation of 1 is; a rudder rate of 0 is not
    positive (refused as such, not as radians); a preview range is two numbers; the radar's settings are
    recorded when the command line (split as a shell splits it) asks for the radar; a subcommand without
    --bound records bound false; the config block's yaw load is the load model's setting, and false for the
    slides' model."""
    from rhc.studies.cli import build_parser
    from rhc.studies.cli.options import _base_config, _config_block, _describe_preview, _preview_block

    parser = build_parser()
    assert parser.parse_args(["run", "--heading-limit", "90"]).heading_limit == 90.0
    assert parser.parse_args(["run", "--heading-limit", "1"]).heading_limit == 1.0  # the bottom of [1, 90] deg
    assert parser.parse_args(["run", "--preview-correlation", "1"]).preview_correlation == 1.0  # (0, 1]
    assert parser.parse_args(["run"]).preview_correlation == 0.93  # its help's default
    with pytest.raises(SystemExit):
        main(["run", "--preview-correlation", "0"])
    assert "--preview-correlation: must be in (0, 1], got '0'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["run", "--rudder-limits", "25,0"])
    assert "'25,0': the angle must be in (0, 90) deg and the rate positive" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["run", "--preview", "radar", "--preview-range", "100"])
    assert "must be NEAR,FAR in m, got '100'" in capsys.readouterr().err
    args = parser.parse_args(shlex.split("run --scenario A --preview radar --preview-noise 0.2 --horizon 40"))
    base = _sailed_config(args)
    assert _preview_block(base)["preview_noise"] == 0.2 and _describe_preview(base).startswith("radar, cells ")
    compare = parser.parse_args(["compare"])
    assert _config_block(compare, _base_config(compare), ["compare"])["bound"] is False
    # The yaw load is the load model's only ("auto": chosen on the record): the slides' model records none.
    for argv, yaw in ((["run"], "auto"), (["run", "--no-yaw-load"], False),
                      (["run", "--disturbance", "slides"], False)):
        args = parser.parse_args(argv)
        assert _config_block(args, _base_config(args), argv)["yaw_load"] == yaw, argv
    # The rudder's limits in deg and deg/s, the units their names say: the naval machinery's 25 and 20, or those given.
    for argv, limits in ((["run"], (25.0, 20.0)), (["run", "--rudder-limits", "20,10"], (20.0, 10.0))):
        args = parser.parse_args(argv)
        block = _config_block(args, _base_config(args), argv)
        assert (block["u_max_deg"], block["rate_deg_s"]) == pytest.approx(limits, rel=1e-12), argv


def _sailed_config(args):
    from rhc.studies.cli.options import _base_config, _sailed, _sailing

    base = _base_config(args)
    return _sailed(args, base, _sailing(args, vessel=base.vessel))


def test_comparators_a_hull_cannot_have_are_left_out_unless_asked_for(capsys):
    """On a directionally unstable hull (a full 89 m supply-vessel form at 6 m/s) the thesis comparators cannot
    be designed: the default list leaves them out with a note whatever else the command line says; naming
    them with --controllers is refused, naming each and what to give instead."""
    from plant.hulls import LinearHull
    from rhc.studies.cli.run import _designable
    from rhc.studies.experiment import CONTROLLERS, ExperimentConfig

    hull = LinearHull(name="psv", length=89.0, beam=20.0, draught=6.5, block_coefficient=0.658, GM=3.0, KG=7.8,
                      speed_range=(2.0, 7.5))
    cfg = ExperimentConfig(vessel=hull, scenario=replace(SCENARIOS["A"], speed=6.0))
    assert _designable(list(CONTROLLERS), cfg, shlex.split("run --bound --vessel psv.py:PSV")) == ["open", "rhc"]
    assert capsys.readouterr().err.startswith("rrs: note: cheap, notch, double-notch left out: they cannot be "
                                              "designed on the psv at 11.7 kn")
    for asked in ("--controllers open,rhc,notch", "--controllers=open,rhc,notch"):
        with pytest.raises(ValueError, match=r"notch cannot be designed on the psv at 11.7 kn .*; sail without "
                                             r"them: --controllers open,rhc$"):
            _designable(["open", "rhc", "notch"], cfg, shlex.split(f"run {asked}"))


def test_every_subcommand_parses_the_documented_defaults_and_refuses_a_zero_horizon(capsys):
    """``rrs operability``'s criteria default to ``Criteria()``'s (4 deg roll RMS, 0.1 g, 1 MII a minute);
    ``rrs export``'s heading constraint to ``ExperimentConfig``'s ("soft"); ``rrs compare --horizon 0`` is
    refused as ``rrs run``'s is; ``horizon-study``'s mean +- SD column prints the SD."""
    from rhc.studies.cli import build_parser
    from rhc.studies.cli.horizon_study import _pm
    from rhc.studies.experiment import ExperimentConfig
    from rhc.studies.operability import Criteria

    parser, crit = build_parser(), Criteria()
    args = parser.parse_args(["operability"])
    assert (args.roll_limit, args.lateral_acc_limit, args.mii_limit) == (crit.roll_rms_deg, crit.lateral_acc_rms_g,
                                                                     crit.mii_per_min) == (4.0, 0.1, 1.0)
    assert parser.parse_args(["export", "--fmu", "x.fmu"]).heading_constraint == ExperimentConfig().heading_constraint
    assert ExperimentConfig().heading_constraint == "soft"
    for command in ("compare", "run", "horizon-study"):
        with pytest.raises(SystemExit) as exc:
            main(shlex.split(f"{command} --horizon{'s' if command == 'horizon-study' else ''} 0"))
        assert exc.value.code == 2
    capsys.readouterr()
    assert _pm({"x": 40.0, "x_std": 3.0}, "x") == "  40.0 +-    3.0"
    assert _pm({"x": 40.0}, "x") == "  40.0 +-    n/a"


def test_the_bound_line_gives_the_bound_and_each_controllers_share_but_the_open_loops():
    """``rrs run --bound``'s line: the clairvoyant bound's roll RMS reduction to 0.1 point and the share of it
    each controller reached in percent (n/a where none), the open loop left out (its share is no controller's);
    none without a bound."""
    from rhc.studies.cli.output import _bound_line

    summary = {"open": {"bound_roll_rms_reduction_pct": 52.94, "fraction_of_bound": None},
               "rhc": {"bound_roll_rms_reduction_pct": 52.94, "fraction_of_bound": 0.7371},
               "notch": {"bound_roll_rms_reduction_pct": 52.94, "fraction_of_bound": None}}
    assert " ".join(_bound_line(summary, ["open", "rhc", "notch"]).split()) == (
        "Clairvoyant bound (exact loads, both rudder bounds): 52.9 % roll RMS reduction; share of it reached: "
        "rhc 73.7%, notch n/a")
    assert _bound_line({"open": {}, "rhc": {"bound_roll_rms_reduction_pct": None}}, ["open", "rhc"]) is None


def test_a_time_series_csv_holds_each_quantity_in_its_headers_unit(tmp_path, capsys):
    """``--timeseries``: a run's roll, roll rate, yaw, command and rudder angle in rad (rad/s) are written in
    deg (deg/s) beside the time in s, numpy's degrees of each to the file's 6 significant digits, the command
    held over each control period (two rows of a 0.125 s grid at 0.25 s)."""
    from types import SimpleNamespace

    from rhc.studies.cli.output import _write_timeseries

    t = 0.125 * np.arange(9)
    res = SimpleNamespace(t=t, t_ctrl=t[::2][:-1], command=np.array([0.1, -0.2, 0.05, 0.3]),
                          roll=0.05 * np.sin(t), roll_rate=0.05 * np.cos(t), yaw=0.01 * t,
                          delta=0.02 * np.sin(2 * t))
    _write_timeseries(str(tmp_path), {"results": {("A", 0): {"rhc": res}}})
    assert "1 time series (CSV) in" in capsys.readouterr().out
    data = np.loadtxt(tmp_path / "A_r0_rhc.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(data[:, 0], t, rtol=1e-6)
    for col, rad in ((1, res.roll), (2, res.roll_rate), (3, res.yaw), (5, res.delta)):
        np.testing.assert_allclose(data[:, col], np.degrees(rad), rtol=1e-5, atol=1e-9)
    np.testing.assert_allclose(data[:, 4], np.degrees([0.1, 0.1, -0.2, -0.2, 0.05, 0.05, 0.3, 0.3, 0.3]), rtol=1e-5)


@pytest.mark.parametrize("realisations, warned", [(1, True), (2, True), (3, False), (10, False)])
def test_a_study_of_fewer_than_three_realisations_a_cell_is_warned_of(capsys, realisations, warned):
    """``rrs horizon-study`` and ``rrs operability`` warn on stderr below 3 realisations a cell (a mean of one
    or two is noise-dominated), naming the count and the remedy."""
    from rhc.studies.cli.output import _warn_few

    _warn_few(realisations)
    err = capsys.readouterr().err
    if warned:
        assert err == (f"rrs: warning: {realisations} realisation(s) per cell: a cell's mean is noise-dominated "
                       "(the RHC can look worse than the open loop); give --realisations 3 or more\n")
    else:
        assert err == ""


def test_rrs_horizon_study_states_n10_against_n1_from_its_own_summary(tmp_path, capsys):
    """One realisation of case A (``--scenarios A``: that case alone) at N = 1 and 10: the JSON's ``n10_vs_n1``
    block is the summary's two roll reductions, their difference in points and that difference over the N = 1
    reduction in percent, recomputed here from the summary; the printed line says the same."""
    js = tmp_path / "h.json"
    assert main(["horizon-study", "--scenarios", "A", "--horizons", "1,10", "--realisations", "1",
                 "--duration", "30", "--identification", "60", "--workers", "1", "--json", str(js),
                 "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    data = json.loads(js.read_text())
    assert list(data["summary"]) == ["A"] and data["config"]["scenarios"] == ["A"]  # the one asked for, no other
    rhc = data["summary"]["A"]["rhc"]["load"]
    r1, r10 = rhc["1"]["roll_rms_reduction_pct"], rhc["10"]["roll_rms_reduction_pct"]
    assert r1 > 0 and r10 != r1
    block = data["n10_vs_n1"]["A"]["load"]
    assert block["n1_pct"] == r1 and block["n10_pct"] == r10
    assert block["n10_minus_n1_points"] == pytest.approx(r10 - r1, abs=1e-12)
    assert block["n10_over_n1_relative_pct"] == pytest.approx(100 * (r10 - r1) / r1, rel=1e-12)
    assert (f"load model, N = 10 vs N = 1: {r1:.1f} % -> {r10:.1f} %, {r10 - r1:+.1f} points "
            f"({100 * (r10 - r1) / r1:+.1f} % relative); slides: about +10 %") in out
    assert (tmp_path / "horizon_study.png").exists()


@pytest.mark.parametrize("name", ["naval", "container"])
def test_the_built_in_hulls_are_directionally_stable_at_their_first_scenarios_speed(name):
    """Every eigenvalue of the sway-roll-yaw block of the linearisation (numpy) has a negative real part, the
    container ship's slowest within 0.01 1/s of zero: ``rrs vessels --check`` calls each stable."""
    from plant.hulls.interface import load_vessel
    from plant.hulls.linearize import lateral_model
    from plant.scenarios import default_scenario, scenario
    from rhc.studies.cli.vessels import _steering

    vessel, rudder = load_vessel(name)
    speed = scenario(default_scenario(name)).speed
    top = np.linalg.eigvals(lateral_model(vessel, rudder, speed)[0][:4, :4]).real.max()
    assert top < 0 and (name != "container" or top > -0.01)
    assert _steering(vessel, rudder, speed).startswith(f"directionally stable at {speed / (1852 / 3600):.3g} kn")


@pytest.mark.parametrize("dims, stable", [
    ({}, True),  # the template's 90 m corvette-like hull
    ({"length": 89.0, "beam": 20.0, "draught": 6.5, "block_coefficient": 0.658, "GM": 3.0, "KG": 7.8,
      "speed_range": (2.0, 7.5)}, False),  # a full 89 m supply-vessel form
])
def test_rrs_vessels_check_says_whether_the_hull_is_directionally_stable(dims, stable):
    """Against the linear-theory criterion ``C = Y_v N_r - N_v (Y_r - m U) > 0`` (Clarke et al. 1983) of the
    sway-yaw derivatives: well clear of its zero for both hulls (C / (Y_v N_r) = 0.28 and -0.58 at 6 m/s)."""
    from rhc.studies.cli.vessels import _steering

    hull, U = LinearHull(name="t", **dims), 6.0
    c, L, half, m = hull.coefficients(), hull.length, 0.5 * hull.rho, hull.mass
    Yv, Yr = half * L**2 * U * c["Yv"], half * L**3 * U * c["Yr"]
    Nv, Nr = half * L**3 * U * c["Nv"], half * L**4 * U * c["Nr"]
    assert (Yv * Nr - Nv * (Yr - m * U) > 0) is stable
    line = _steering(hull, hull.rudder, U)
    assert line.startswith("directionally stable at 11.7 kn" if stable else "directionally unstable at 11.7 kn")
    assert stable or "rrs run leaves out the thesis comparators" in line
    if not stable:
        from plant.hulls.linearize import linear_matrices

        top = np.linalg.eigvals(linear_matrices(hull, hull.rudder, U)[0][:4, :4]).real.max()
        assert f"a sway-roll-yaw mode at {top:+.4g} 1/s, growing e-fold in {1 / top:.3g} s)" in line


def test_rrs_vessels_check_states_the_hulls_particulars_in_the_terminals_units():
    """The speed range in m/s and kn (1852 / 3600 m/s a knot) with its Froude numbers U / sqrt(g L), the
    steering machinery in deg and deg/s (limits that are not whole degrees keep their fraction), and the
    settings derived at the speed (``hull_settings``)."""
    from rhc.settings import hull_settings
    from rhc.studies.cli.vessels import _particulars

    hull = LinearHull(name="t", max_angle=math.radians(27.5), max_rate=math.radians(6.5), speed_range=(2.0, 8.0))
    text = _particulars(hull, hull.rudder, 6.0)
    kn = 1852 / 3600
    froude = [u / math.sqrt(9.81 * hull.length) for u in (2.0, 8.0)]
    assert (f"  speed range 2-8 m/s ({2 / kn:.3g}-{8 / kn:.3g} kn), Froude number {froude[0]:.2f}-{froude[1]:.2f} "
            f"at L = {hull.length:g} m\n") in text
    assert f"  steering machinery 27.5 deg, 6.5 deg/s, servo {hull.machinery()['time_constant']:g} s;" in text
    s = hull_settings(hull, hull.rudder, 6.0)
    assert (f"derived at this speed: roll period {s.roll_period:.3g} s, horizon N = {s.horizon}, load model "
            f"AR({s.load_order}), identification {s.identification_time:g} s") in text


@pytest.mark.parametrize("name", ["naval", "container"])
def test_rrs_vessels_check_sails_the_middle_of_the_speed_range_by_default(capsys, name):
    """Without ``--speed`` the checks run at the middle of the hull's speed range, as its help says; the hull's
    description names its deck point."""
    from plant.hulls.interface import load_vessel

    lo, hi = load_vessel(name)[0].speed_range
    middle = 0.5 * (lo + hi)
    assert main(["vessels", "--check", name]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"{name} at {middle / (1852 / 3600):.3g} kn ({middle:.4g} m/s): every check passed")
    # The deck point of the MII as deck_point gives it (the naval vessel's is off the midship section).
    from plant.hulls.interface import deck_point

    x, z = deck_point(load_vessel(name)[0])
    assert f"MII counted at deck point x = {x:g} m, z = {z:g} m (z down)" in " ".join(out.split())


@pytest.mark.parametrize("name", ["naval", "container"])
def test_rrs_vessels_check_takes_both_ends_of_the_speed_range_and_refuses_a_hundredth_of_a_knot_beyond(capsys, name):
    """The speed range is closed: ``--speed`` at its bottom and its top (in kn, each round-tripping to the range's
    m/s exactly) passes the checks; 0.01 kn below or above is refused, naming the option and the range."""
    from plant.hulls.interface import load_vessel

    kn = 1852 / 3600
    lo, hi = load_vessel(name)[0].speed_range
    for speed in (lo, hi):
        assert main(["vessels", "--check", name, "--speed", repr(speed / kn)]) == 0
        out = capsys.readouterr().out
        assert out.startswith(f"{name} at {speed / kn:.3g} kn ({speed:.4g} m/s): every check passed")
    for beyond in (lo / kn - 0.01, hi / kn + 0.01):
        try:
            code = main(["vessels", "--check", name, "--speed", repr(beyond)])
        except SystemExit as exc:
            code = exc.code
        err = capsys.readouterr().err
        assert code == 2 and err.startswith(f"rrs: error: --speed {beyond:g} kn lies outside the {name} model's speed "
                                            f"range {lo / kn:.3g}-{hi / kn:.3g} kn")


def test_rrs_compare_prints_the_thesis_grid_its_json_holds_and_the_largest_gaps(tmp_path, capsys):
    """On the naval vessel ``rrs compare`` prints one row per thesis cell - each design's variance reduction
    through eq. 2.13, through our hull and the thesis figure, to the percent - the same as its JSON's
    ``thesis_grid``, and under them the largest absolute gap of each against the thesis, recomputed here from
    the JSON (a design above the thesis in one cell and below it in another counts by the larger)."""
    js = tmp_path / "c.json"
    assert main(["compare", "--scenarios", "A", "--realisations", "1", "--duration", "30", "--identification", "60",
                 "--scheduler", "none", "--json", str(js), "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    grid = json.loads(js.read_text())["thesis_grid"]
    assert len(grid) == 12
    designs = ("cheap", "notch", "double-notch")
    for row in grid:
        cells = " | ".join(f"{row[d]['var_pct']:4.0f} {row[d]['hull_var_pct']:4.0f} {row[d]['thesis_rms_pct']:4.0f}"
                           .ljust(14) for d in designs)
        assert f"{row['period_s']:5.0f} {row['heading']:<10} {row['omega_e']:5.3f} | {cells}" in out
    for key, what in (("var_pct", "eq. 2.13"), ("hull_var_pct", "our hull")):
        gaps = [max(abs(r[d][key] - r[d]["thesis_rms_pct"]) for r in grid) for d in designs]
        signed = [max(r[d][key] - r[d]["thesis_rms_pct"] for r in grid) for d in designs]
        assert f"  largest |ours through {what} - thesis|: cheap {gaps[0]:.0f}, notch {gaps[1]:.0f}, " \
               f"double-notch {gaps[2]:.0f} points" in out
        assert key != "var_pct" or signed != gaps  # the notch's largest gap is below the thesis
    assert (tmp_path / "thesis_grid.png").stat().st_size > 10_000


def test_rrs_compare_prints_each_cases_table_from_that_cases_runs(tmp_path, capsys):
    """``rrs compare --scenarios A,B``: each case's table holds that case's runs alone, its open-loop roll RMS
    the JSON's runs of that scenario (one realisation each, to the table's 0.01 deg)."""
    js = tmp_path / "c.json"
    assert main(["compare", "--scenarios", "A,B", "--realisations", "1", "--duration", "10", "--identification", "60",
                 "--scheduler", "none", "--json", str(js), "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    runs = json.loads(js.read_text())["runs"]
    printed = {}
    for sc in ("A", "B"):
        block = out.split(f"Case {sc}:\n", 1)[1]
        row = next(line for line in block.splitlines() if line.startswith("open "))
        (want,) = [r["roll_rms_deg"] for r in runs if r["scenario"] == sc and r["controller"] == "open"]
        printed[sc] = float(row.split()[1])
        assert printed[sc] == pytest.approx(want, abs=0.0051)
    assert abs(printed["A"] - printed["B"]) > 1.0


def test_the_wide_tables_bound_columns_follow_the_roll_reduction_they_bound():
    """``--wide --bound``: the clairvoyant bound and the share of it reached stand right after the roll RMS
    reduction (controller, roll RMS, open, RMS red, bound, % of bound, then the MII columns), each row's own."""
    from rhc.studies.cli.output import format_table

    summary = {"open": {"roll_rms_deg": 7.45, "roll_rms_open_deg": 7.45, "roll_rms_reduction_pct": 0.0,
                        "bound_roll_rms_reduction_pct": 52.94, "fraction_of_bound": None},
               "rhc": {"roll_rms_deg": 4.45, "roll_rms_open_deg": 7.45, "roll_rms_reduction_pct": 40.4,
                       "bound_roll_rms_reduction_pct": 52.94, "fraction_of_bound": 0.763}}
    lines = format_table(summary, ["open", "rhc"], wide=True).splitlines()
    heads = [h.strip() for h in lines[0].split(" | ")]
    assert heads[:7] == ["controller", "roll RMS [deg]", "open [deg]", "RMS red [%]", "bound [%]", "% of bound",
                         "MII/min"]
    rhc = [c.strip() for c in lines[3].split(" | ")]
    assert rhc[:6] == ["rhc", "4.45", "7.45", "40.4", "52.9", "76.3%"]


def test_a_list_default_is_shown_as_the_comma_list_that_parses_back_to_it():
    """``--help`` shows a list default as one would type it (``1,2,5,10,15,20``, not ``[1, 2, ...]``), and typing
    what it shows gives the default back, for every option of every command."""
    import argparse

    from rhc.studies.cli import build_parser

    commands = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)).choices
    shown = 0
    for name, sub in commands.items():
        text = "".join(sub.format_help().split())  # without the line breaks argparse puts anywhere in a long list
        for action in sub._actions:
            if not isinstance(action.default, list) or "default" in (action.help or ""):
                continue
            typed = ",".join(str(v) for v in action.default)
            assert f"(default:{typed})" in text, (name, action.dest)
            assert action.type(typed) == action.default, (name, action.dest)
            shown += 1
    assert shown >= 4
    assert "(default: 1,2,5,10,15,20)" in " ".join(commands["horizon-study"].format_help().split())
    headings = next(a for a in commands["operability"]._actions if a.dest == "headings")
    assert "(default: 0:180:15)" in headings.help and headings.type("0:180:15") == headings.default
