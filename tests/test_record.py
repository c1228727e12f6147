"""A ship's own open-loop log (rhc.studies.record): read from CSV as written, and the controller it gives the
same as the one a simulated realisation gives from the same record."""

import warnings
from dataclasses import replace

import numpy as np
import pytest

from plant.scenarios import scenario
from rhc.studies.experiment import ExperimentConfig, Realisation
from rhc.studies.operability import sailing_condition
from rhc.studies.record import COLUMNS, OpenLoopRecord, controller_from_record, read_record


def _write(path, y, u, extra=True):
    with open(path, "w") as fh:
        fh.write(("t," if extra else "") + ",".join(COLUMNS) + "\n")
        for k, (row, c) in enumerate(zip(y, u, strict=True)):
            cells = ["" if not np.isfinite(v) else repr(float(v)) for v in row]
            fh.write((f"{0.25 * k}," if extra else "") + ",".join([*cells, repr(float(c))]) + "\n")


def _written_and_read(path, y, u, refused: str | None):
    """Write ``y, u`` to ``path`` and read it back (0.25 s rows, 30 s at least): refused with a message matching
    ``refused``, or read (returned) where ``refused`` is None."""
    _write(path, y, u)
    if refused is None:
        return read_record(str(path), 0.25, 30.0)
    with pytest.raises(ValueError, match=refused):
        read_record(str(path), 0.25, 30.0)
    return None


@pytest.fixture(scope="module")
def real():
    return Realisation(replace(ExperimentConfig(), identification_time=100.0, duration=30.0), 0)


def test_a_log_gives_the_controller_a_realisation_gives_from_the_same_record(real, tmp_path):
    """The record written to CSV (17 significant digits, a time column the reader ignores, a dropout as an
    empty cell) and read back is the realisation's to the bit; the controller identified on it commands what
    the realisation's RHC commands, to the bit, over 40 steps of the realisation's own measurements."""
    y = real.ident.y.copy()
    y[10, 2] = np.nan
    path = tmp_path / "log.csv"
    _write(path, y, real.ident.command)
    record = read_record(str(path), 0.25, 30.0)
    np.testing.assert_array_equal(record.y, y)
    np.testing.assert_array_equal(record.command, real.ident.command)
    exact = OpenLoopRecord(real.ident.y, real.ident.command)
    ours, theirs = controller_from_record(real.config, exact), real.controller("rhc")
    assert ours.u_prev == theirs.u_prev
    np.testing.assert_array_equal(ours.kalman.x, theirs.kalman.x)
    rng = np.random.default_rng(1)
    for _ in range(40):
        m = real.ident.y[-1] + rng.normal(0, 0.002, 4)
        assert ours.step(m) == theirs.step(m)


def test_the_hand_over_command_is_the_logs_last_within_the_rudder_limit(real):
    """The previous command handed over is the record's last one, clipped to the configuration's limit on
    either side (a log may hold a command beyond what this controller may give)."""
    u_max = real.config.u_max
    for last, handed in ((0.1, 0.1), (1.2 * u_max, u_max), (-1.2 * u_max, -u_max)):
        u = real.ident.command.copy()
        u[-1] = last
        assert controller_from_record(real.config, OpenLoopRecord(real.ident.y, u)).u_prev == handed


def test_the_logs_controller_gates_a_corrupt_first_live_frame(real):
    """Handed over where the log ends, the filter has run over the log's last ``warm_up`` s: a first live frame
    whose roll is 11 deg off is rejected whole, as the realisation's own RHC rejects it."""
    ctrl = controller_from_record(real.config, OpenLoopRecord(real.ident.y, real.ident.command))
    ctrl.step(real.ident.y[-1] + np.array([0.0, 0.0, 0.2, 0.0]))
    assert ctrl.fault_counts["measurement_gated"] == 4


@pytest.mark.parametrize("yaw", [False, True])
def test_a_log_gives_the_realisations_controller_with_the_yaw_load_fixed_either_way(real, yaw):
    """``yaw_load`` given as True or False (not "auto"): the record's controller is the realisation's, to the
    bit, in its filter's state and in 10 steps of commands."""
    config = replace(real.config, yaw_load=yaw)
    twin = Realisation(config, 0)
    ours, theirs = controller_from_record(config, OpenLoopRecord(twin.ident.y, twin.ident.command)), \
        twin.controller("rhc")
    np.testing.assert_array_equal(ours.kalman.x, theirs.kalman.x)
    assert ours.model.A.shape == theirs.model.A.shape
    for m in twin.ident.y[-10:]:
        assert ours.step(m) == theirs.step(m)


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.replace("phi,", "roll,", 1), r"no column phi in the header"),
    (lambda t: t.replace("\n0.25,", "\n0.25,x", 1), r"line 3: want numbers in p, r, phi, psi, u"),
    (lambda t: "\n".join(t.splitlines()[:50]) + "\n", r"49 rows are 12.25 s at 0.25 s a row; the identification "
                                                        r"needs at least 30 s"),
])
def test_a_log_that_is_not_what_it_must_be_is_refused_naming_the_line_or_column(real, tmp_path, edit, message):
    path = tmp_path / "log.csv"
    _write(path, real.ident.y, real.ident.command)
    path.write_text(edit(path.read_text()))
    with pytest.raises(ValueError, match=message):
        read_record(str(path), 0.25, 30.0)


def test_a_log_in_degrees_or_without_commands_is_refused(real, tmp_path):
    path = tmp_path / "log.csv"
    _write(path, np.degrees(real.ident.y), np.degrees(real.ident.command))
    top = [np.abs(np.degrees(v)).max() for v in (real.ident.command, real.ident.y[:, 2], real.ident.y[:, 3])]
    assert top[0] > np.pi / 2 and top[1] > 2 * np.pi and top[2] < 2 * np.pi  # the heading in deg: within 2 pi
    with pytest.raises(ValueError, match=rf"log.csv: u reaches {top[0]:.4g}, phi reaches {top[1]:.4g}: angles "
                                         r"beyond pi/2 \(u\) or 2 pi \(phi, psi\) look like degrees: give radians"):
        read_record(str(path), 0.25, 30.0)
    # Each angle channel alone in degrees is refused too, and named: the roll, the heading, the rudder.
    for column, scale, name in ((2, 20.0, "phi"), (3, 10.0, "psi"), (None, 60.0, "u")):
        y = real.ident.y.copy()
        if column is not None:
            y[:, column] = scale + np.degrees(y[:, column])
        _write(path, y, real.ident.command if column is not None else real.ident.command * scale)
        with pytest.raises(ValueError, match=rf"log.csv: {name} reaches [0-9.]+: angles beyond"):
            read_record(str(path), 0.25, 30.0)
    # A missing command names the first line without one (the header is line 1).
    u = real.ident.command.copy()
    u[[5, 9]] = np.nan
    _write(path, real.ident.y, u)
    with pytest.raises(ValueError, match="line 7: the rudder command u must be given on every row"):
        read_record(str(path), 0.25, 30.0)
    with pytest.raises(ValueError, match="a record identifies the load model"):
        controller_from_record(replace(real.config, disturbance="slides"),
                               OpenLoopRecord(real.ident.y, real.ident.command))


def _log(path, t, y, u):
    with open(path, "w") as fh:
        fh.write("t," + ",".join(COLUMNS) + "\n")
        for tk, row, c in zip(t, y, u, strict=True):
            fh.write(f"{float(tk)!r}," + ",".join(repr(float(v)) for v in (*row, c)) + "\n")


def test_a_logs_clock_may_jitter_but_not_skip_a_row_or_run_at_another_rate(real, tmp_path):
    """Time stamps from a real logger: at a Unix-time offset with 5 ms of seeded jitter, accepted; one row
    dropped (a step of 0.5 s), named at its line; a first step 9.6 % off accepted, 10.4 % off refused and named
    at line 3 (``CLOCK_TOLERANCE``); a clock at 0.24 s a row, every step within 10 %, refused
    by its span (399 rows x 0.01 s = 3.99 s short), as is one 0.16 s short and not one 0.12 s short (half a
    period)."""
    from rhc.studies.record import CLOCK_TOLERANCE

    assert CLOCK_TOLERANCE == 0.1
    y, u = real.ident.y[:400], real.ident.command[:400]
    t = 1.7e9 + 0.25 * np.arange(400)
    path = tmp_path / "log.csv"
    _log(path, t + np.random.default_rng(3).uniform(-0.005, 0.005, 400), y, u)
    np.testing.assert_array_equal(read_record(str(path), 0.25, 30.0).command, u)
    keep = np.r_[0:40, 41:400]
    _log(path, t[keep], y[keep], u[keep])
    with pytest.raises(ValueError, match=r"line 42: the time column t steps by 0.5 s there; the rows must be 0.25 "
                                         r"s apart \(one per control period, to 10%\)"):
        read_record(str(path), 0.25, 30.0)
    for first, ok in ((0.226, True), (0.274, True), (0.224, False), (0.276, False)):
        t0 = 0.25 * np.arange(400)
        t0[0] = 0.25 - first
        _log(path, t0, y, u)
        if ok:
            read_record(str(path), 0.25, 30.0)
        else:
            with pytest.raises(ValueError, match=r"log.csv, line 3: the time column t steps by"):
                read_record(str(path), 0.25, 30.0)
    _log(path, 0.24 * np.arange(400), y, u)
    with pytest.raises(ValueError, match=r"the time column t spans 95.76 s over 400 rows, where one row every 0.25 s "
                                         r"spans 99.75 s"):
        read_record(str(path), 0.25, 30.0)
    _log(path, 0.2497 * np.arange(400), y, u)  # 0.12 s short over the log: within half a period
    read_record(str(path), 0.25, 30.0)
    _log(path, 0.2496 * np.arange(400), y, u)  # 0.16 s short
    with pytest.raises(ValueError, match=r"spans 99.5904 s over 400 rows"):
        read_record(str(path), 0.25, 30.0)


def test_a_heading_that_wraps_at_north_is_read_as_the_continuous_heading(real, tmp_path):
    """A gyro's heading in [0, 2 pi): a course about north, wrapped, reads back as the heading logged (to
    rounding), a dropout kept; a heading of 7 rad (beyond one turn) is refused as degrees, 6.2 rad is not; a
    command of 2 rad is refused, pi/2 is not."""
    y = real.ident.y.copy()
    k = np.arange(len(y))
    y[:, 3] = 0.3 * np.sin(2 * np.pi * k / 200)
    y[50, 3] = np.nan
    wrapped = y.copy()
    wrapped[:, 3] = np.mod(y[:, 3], 2 * np.pi)
    assert np.nanmax(wrapped[:, 3]) > 6.0
    path = tmp_path / "log.csv"
    _write(path, wrapped, real.ident.command)
    back = read_record(str(path), 0.25, 30.0)
    np.testing.assert_allclose(back.y[:, 3], y[:, 3], rtol=0, atol=1e-12)
    assert np.isnan(back.y[50, 3]) and np.array_equal(back.y[:, :3], y[:, :3], equal_nan=True)
    u = real.ident.command.copy()
    for last, refused in ((2.0, True), (np.pi / 2, False)):  # a command beyond 90 deg is degrees; 90 deg is not
        u[-1] = last
        got = _written_and_read(path, real.ident.y, u, "look like degrees: give radians" if refused else None)
        assert refused or got.command[-1] == last
    for heading, refused in ((7.0, True), (6.2, False)):
        y[:, 3] = heading
        got = _written_and_read(path, y, real.ident.command, "look like degrees: give radians" if refused else None)
        assert refused or got.y[0, 3] == heading


# The CLI prints its warnings through Python's filters, which `-W ignore` or PYTHONWARNINGS may silence.
@pytest.mark.filterwarnings("default::UserWarning")
def test_a_log_too_short_for_the_hulls_load_model_is_warned_of_with_the_orders(real, tmp_path, capsys):
    """A 30 s log for settings that ask 100 s and AR(q): the controller is built on the AR order 120 samples
    fit (10 q + 10), with a warning that states both lengths and both orders, shown at the caller's line; a log
    a little short that fits the order asked is not warned of, nor is one as long as asked; rrs export says it
    as one line."""
    from rhc.studies.cli import main
    from rhc.studies.experiment import IDENTIFICATION_MIN

    asked = real.config.derived_settings()["load_order"]["value"]
    short = OpenLoopRecord(real.ident.y[-120:], real.ident.command[-120:])
    with pytest.warns(UserWarning, match=r"the record is 30 s, shorter than the 100 s of identification this "
                                         r"hull's settings ask \(ExperimentConfig.identification\): its load model "
                                         rf"is AR\(11\) where the settings ask AR\({asked}\)") as caught:
        controller_from_record(real.config, short)
    assert caught[0].filename == __file__  # the caller's line, as a user's script would be shown
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        controller_from_record(real.config, OpenLoopRecord(real.ident.y[8:], real.ident.command[8:]))  # 98 s
        controller_from_record(real.config, OpenLoopRecord(real.ident.y, real.ident.command))  # the whole 100 s
    path = tmp_path / "log.csv"
    _write(path, real.ident.y[-120:], real.ident.command[-120:])
    assert read_record(str(path)).command.size == 120  # defaults: 0.25 s rows, at least IDENTIFICATION_MIN s
    fast = tmp_path / "fast.csv"
    fast.write_text("\n".join(["t,p,r,phi,psi,u", *[f"{0.125 * k},0,0,0,0,0" for k in range(400)]]) + "\n")
    with pytest.raises(ValueError, match=r"fast.csv, line 3: the time column t steps by 0.125 s there; the rows "
                                         r"must be 0.25 s apart"):
        read_record(str(fast))
    tiny = tmp_path / "tiny.csv"
    _write(tiny, real.ident.y[:119], real.ident.command[:119])
    with pytest.raises(ValueError, match=f"119 rows are 29.75 s .* needs at least {IDENTIFICATION_MIN:g} s"):
        read_record(str(tiny))
    assert main(["export", "--fmu", str(tmp_path / "x.fmu"), "--record", str(path), "--speed", "15",
                 "--identification", "100"]) == 0
    err = capsys.readouterr().err
    assert err.startswith("rrs: warning: the record is 30 s, shorter than the 100 s") and err.count("\n") == 1


@pytest.mark.parametrize("column, angle", [(0, 2), (1, 3)])
def test_a_rate_logged_in_deg_per_s_beside_angles_in_rad_is_refused_naming_it(real, tmp_path, column, angle):
    """A rate's RMS is about that of its angle's change per row over 0.25 s (the realisation's record: at most
    1.05); logged in deg/s it is 57 times more. The ratio in the message is recomputed here."""
    y = real.ident.y.copy()
    for k, a in ((0, 2), (1, 3)):
        ratio = np.sqrt(np.mean(y[1:, k] ** 2) / np.mean((np.diff(y[:, a]) / 0.25) ** 2))
        assert 0.05 < ratio <= 1.05, (k, ratio)
    y[:, column] = np.degrees(y[:, column])
    ratio = np.sqrt(np.mean(y[1:, column] ** 2) / np.mean((np.diff(y[:, angle]) / 0.25) ** 2))
    path = tmp_path / "log.csv"
    _write(path, y, real.ident.command)
    name, of = ("p", "phi") if column == 0 else ("r", "psi")
    with pytest.raises(ValueError, match=rf"log.csv: the RMS of {name} is {ratio:.3g} times that of {of}'s change "
                                         rf"per row over 0.25 s .*: {name} looks like deg/s; give rad/s"):
        read_record(str(path), 0.25, 30.0)
    # Three times the rate (at the limit, with the angle's change as it is) still passes; a hair more does not.
    y = real.ident.y.copy()
    scale = 3.0 / np.sqrt(np.mean(y[1:, column] ** 2) / np.mean((np.diff(y[:, angle]) / 0.25) ** 2))
    for factor, refused in ((0.999, False), (1.001, True)):
        z = y.copy()
        z[:, column] *= scale * factor
        _written_and_read(path, z, real.ident.command, "looks like deg/s" if refused else None)


def test_a_calm_seas_roll_logged_in_degrees_is_refused_by_its_rate(tmp_path):
    """In case A's sea at Hs 0.5 m the naval vessel rolls less than 2 pi degrees, so its roll in degrees passes
    the angles' bound; its roll rate's RMS, about that of the roll's change per row over 0.25 s in rad, is then
    57 times less than it (the ratio recomputed here). A roll ratio of 0.05 (the documented floor) is accepted
    and a hair less refused; the heading's ratio has no floor (a course kept: its change is the gyro's noise)."""
    calm = scenario("A")
    calm = replace(calm, sea=replace(calm.sea, hs=0.5))
    real = Realisation(replace(ExperimentConfig(scenario=calm), identification_time=100.0, duration=30.0), 0)
    y, u = real.ident.y.copy(), real.ident.command
    path = tmp_path / "log.csv"

    def ratio(z, k, a):
        return np.sqrt(np.mean(z[1:, k] ** 2) / np.mean((np.diff(z[:, a]) / 0.25) ** 2))

    assert 0.5 < ratio(y, 0, 2) <= 1.05
    _write(path, y, u)
    read_record(str(path), 0.25, 30.0)
    deg = y.copy()
    deg[:, 2] = np.degrees(deg[:, 2])
    deg[5, 2] = deg[4, 2]  # a sample repeated: one period with no change does not switch the checks off
    assert np.nanmax(np.abs(deg[:, 2])) < 2 * np.pi and ratio(deg, 0, 2) < 0.0175
    _write(path, deg, u)
    with pytest.raises(ValueError, match=rf"log.csv: the RMS of p is {ratio(deg, 0, 2):.3g} times that of phi's "
                                         r"change per row over 0.25 s \(at least 0.05 .*: phi looks like degrees "
                                         r"\(or p is not the roll rate\); give rad"):
        read_record(str(path), 0.25, 30.0)
    for factor, refused in ((1.001, False), (0.999, True)):
        z = y.copy()
        z[:, 0] *= 0.05 / ratio(y, 0, 2) * factor
        _written_and_read(path, z, u, "phi looks like degrees" if refused else None)
    z = y.copy()
    z[:, 1] *= 0.001 / ratio(y, 1, 3)
    _write(path, z, u)
    read_record(str(path), 0.25, 30.0)


def test_a_yaw_load_choice_given_as_a_string_made_at_run_time_is_the_same_choice():
    """``yaw_load="auto"`` read from a file or a command line is a string built at run time, not the interned
    literal: it chooses as the literal does. In case C the choice drops the yaw moment (a smaller model than
    ``yaw_load=True``'s), so a run-time "auto" taken for a true value would show."""
    cfg = replace(ExperimentConfig(scenario=scenario("C")), identification_time=100.0, duration=30.0)
    real = Realisation(cfg, 0)
    record = OpenLoopRecord(real.ident.y, real.ident.command)
    literal = controller_from_record(cfg, record)
    built = controller_from_record(replace(cfg, yaw_load="".join(["au", "to"])), record)
    with_yaw = controller_from_record(replace(cfg, yaw_load=True), record)
    assert literal.model.n == built.model.n < with_yaw.model.n
    np.testing.assert_array_equal(built.model.A, literal.model.A)


def test_the_rate_check_needs_two_pairs_of_a_rate_and_its_angles_change(real, tmp_path):
    """The roll rate in deg/s on only two rows (the rest dropouts), each paired with the roll's change over the
    period before it: refused. On one row (one pair) the ratio is not formed and the record passes."""
    path = tmp_path / "log.csv"
    for rows, refused in ((2, True), (1, False)):
        y = real.ident.y.copy()
        y[:, 0] = np.nan
        y[10:10 + rows, 0] = np.degrees(real.ident.y[10:10 + rows, 0])
        _written_and_read(path, y, real.ident.command, "p looks like deg/s" if refused else None)


def _cosine(a, b):
    """The correlation about zero of ``a`` and ``b`` by scipy's cosine distance (1 - cos)."""
    from scipy.spatial.distance import cosine
    return 1.0 - cosine(a, b)


@pytest.mark.parametrize("edit, name, of", [("swap", "p", "phi"), ("p sign", "p", "phi"), ("r sign", "r", "psi")])
def test_a_rate_swapped_with_its_angle_or_of_the_opposite_sign_is_refused(real, tmp_path, edit, name, of):
    """In case A the realisation's roll rate moves with the roll's change per row (correlation about zero above
    0.95) and its yaw rate with the heading's (above 0.5). The columns p and phi swapped (which the rates' RMS
    ratios pass) or a rate of the opposite sign put the correlation below -0.5: refused with the correlation,
    recomputed here by scipy, and the bound -max(0.15, 4 / sqrt(399)) over the record's 399 pairs."""
    y = real.ident.y.copy()
    assert _cosine(y[1:, 0], np.diff(y[:, 2])) > 0.95 and _cosine(y[1:, 1], np.diff(y[:, 3])) > 0.5
    if edit == "swap":
        y[:, [0, 2]] = y[:, [2, 0]]
    else:
        y[:, 0 if name == "p" else 1] *= -1
    k, a = (0, 2) if name == "p" else (1, 3)
    along = _cosine(y[1:, k], np.diff(y[:, a]))
    assert along < -0.5
    path = tmp_path / "log.csv"
    _write(path, y, real.ident.command)
    bound = -max(0.15, 4 / np.sqrt(399))
    with pytest.raises(ValueError, match=rf"log.csv: {name} moves against {of}'s change per row \(correlation "
                                         rf"{along:.3g}, at least {bound:.3g} over 399 rows\): the columns {name} "
                                         rf"and {of} look swapped, or {name}'s sign is the opposite of {of}'s"):
        read_record(str(path), 0.25, 30.0)


def test_a_head_seas_record_of_sensor_noise_passes_the_rates_correlation_check(tmp_path):
    """In head seas the naval vessel does not roll: its roll record is the sensors' noise, and its rate's
    correlation with the roll's change is that of noise (within 4 / sqrt(n) of zero). The record is read."""
    cfg = replace(ExperimentConfig(scenario=sailing_condition(15, 180, 2.5, 7.5)), identification_time=100.0,
                  duration=30.0)
    real = Realisation(cfg, 0)
    y = real.ident.y
    assert abs(_cosine(y[1:, 0], np.diff(y[:, 2]))) < 0.15
    path = tmp_path / "log.csv"
    _write(path, y, real.ident.command)
    np.testing.assert_array_equal(read_record(str(path), 0.25, 30.0).y, y)


@pytest.mark.parametrize("rows, bound", [(1000, 0.15), (200, 4 / np.sqrt(199))])
def test_the_rates_correlation_bound_is_the_floor_or_four_noise_sds(tmp_path, rows, bound):
    """A synthetic record whose roll rate has the correlation ``rho`` with the roll's change (built from the
    change and a vector orthogonal to it, RMS 0.8 of it): the bound is -0.15 over 999 pairs and -4 / sqrt(199)
    over 199 pairs; a correlation 1 % above it is read, 1 % below refused. The same for the yaw rate."""
    t = 0.25 * np.arange(rows)
    y = np.column_stack([np.zeros(rows), np.zeros(rows), 0.05 * np.sin(1.1 * t), 0.02 * np.sin(0.2 * t)])
    y[:, 0], y[:, 1] = np.r_[0.0, np.diff(y[:, 2]) / 0.25], np.r_[0.0, np.diff(y[:, 3]) / 0.25]
    u = 0.01 * np.sin(0.3 * t)
    rng = np.random.default_rng(3)
    path = tmp_path / "log.csv"
    for k, a in ((0, 2), (1, 3)):
        change = np.diff(y[:, a]) / 0.25
        along = change / np.linalg.norm(change)
        other = rng.normal(size=rows - 1)
        other -= (other @ along) * along
        other /= np.linalg.norm(other)
        for factor, refused in ((0.99, False), (1.01, True)):
            rho = -bound * factor
            z = y.copy()
            z[1:, k] = 0.8 * np.linalg.norm(change) * (rho * along + np.sqrt(1 - rho ** 2) * other)
            assert _cosine(z[1:, k], change) == pytest.approx(rho, rel=1e-9)
            _written_and_read(path, z, u, "moves against" if refused else None)
