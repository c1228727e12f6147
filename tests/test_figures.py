"""The study's figures (rhc.studies.figures): what each plots, in the units its axes name, read back from the
matplotlib objects it draws."""

import math

import numpy as np
import pytest


def test_the_time_series_figure_draws_the_bounds_in_degrees(tmp_path, monkeypatch):
    """The dashed lines of the rudder and rate panels are the bounds given (rad, rad/s) in deg and deg/s."""
    import matplotlib.pyplot as plt

    from plant.simulation import SimulationResult
    from rhc.studies import figures

    made = []
    real_subplots = plt.subplots
    monkeypatch.setattr(figures.plt, "subplots", lambda *a, **k: made.append(real_subplots(*a, **k)) or made[-1])
    t = np.arange(9) * 0.125
    res = SimulationResult(t=t, state=np.zeros((9, 6)), accel=np.zeros((9, 3)), delta=0.01 * t,
                           delta_rate=np.full(9, 0.01), t_ctrl=t[::2], y=np.zeros((5, 4)), command=0.02 * t[::2],
                           status=["solved"] * 5)
    figures.time_series(res, res, tmp_path / "ts.png", u_max=0.3, rate=0.2)
    _, axes = made[0]
    dashed = [sorted(ln.get_ydata()[0] for ln in ax.get_lines() if ln.get_linestyle() == "--") for ax in axes[3:]]
    assert dashed[0] == pytest.approx([-0.3 * 180 / math.pi, 0.3 * 180 / math.pi])
    assert dashed[1] == pytest.approx([-0.2 * 180 / math.pi, 0.2 * 180 / math.pi])
    assert (tmp_path / "ts.png").stat().st_size > 0


def test_the_roll_spectra_figure_integrates_to_the_rolls_variance(tmp_path, monkeypatch):
    """The plotted Welch spectrum is per rad/s: over the encounter frequencies it shows, its integral is the
    roll's variance in deg^2 (Parseval), for a 4 deg amplitude roll at 0.9 rad/s (variance 8 deg^2), and it
    peaks at 0.9 rad/s."""
    from types import SimpleNamespace

    from plant.units import DEG
    from rhc.studies import figures

    shown = []
    monkeypatch.setattr(figures.plt, "close", shown.append)
    t = np.arange(0.0, 600.0, 0.125)
    figures.roll_spectra({"open": SimpleNamespace(t=t, roll=4.0 * DEG * np.sin(0.9 * t))}, tmp_path / "s.png")
    (line,) = shown[0].axes[0].get_lines()
    w, S = line.get_xdata(), line.get_ydata()
    assert np.trapezoid(S, w) == pytest.approx(8.0, rel=0.03)
    assert w[np.argmax(S)] == pytest.approx(0.9, abs=0.05)  # the axis in rad/s: the roll's own frequency
