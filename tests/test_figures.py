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


def _capture(monkeypatch):
    """The figures a function closes, kept to be read back."""
    from rhc.studies import figures

    shown = []
    monkeypatch.setattr(figures.plt, "close", shown.append)
    return shown


def test_the_roll_spectra_figure_draws_the_open_loop_in_grey_and_the_model_in_deg2(tmp_path, monkeypatch):
    """The open loop is the thick grey line, a controller a thin line in the colour cycle's (its first); the
    identified model's spectrum (rad^2 s/rad) is the dashed black line in deg^2 s/rad on its own frequencies."""
    from types import SimpleNamespace

    from matplotlib.colors import to_rgba

    from plant.units import DEG
    from rhc.studies import figures

    shown = _capture(monkeypatch)
    t = np.arange(0.0, 300.0, 0.125)
    # A controller's name is compared by value: here it is built at run time, as the command line's names are.
    runs = {"".join(["op", "en"]): SimpleNamespace(t=t, roll=np.sin(0.9 * t)),
            "rhc": SimpleNamespace(t=t, roll=0.5 * np.sin(t))}
    model = {"omega": np.linspace(0.05, 3.0, 300), "roll_psd": np.full(300, 2e-4), "disturbance": "load"}
    figures.roll_spectra(runs, tmp_path / "s.png", model)
    open_line, rhc_line, model_line = shown[0].axes[0].get_lines()
    assert to_rgba(open_line.get_color()) == to_rgba("0.4") and open_line.get_linewidth() == 1.3
    assert to_rgba(rhc_line.get_color()) == to_rgba("C0") and rhc_line.get_linewidth() == 0.9
    assert model_line.get_linestyle() == "--" and to_rgba(model_line.get_color()) == to_rgba("k")
    np.testing.assert_allclose(model_line.get_ydata(), 2e-4 / DEG**2, rtol=1e-12)
    assert model_line.get_label() == "identified load model (open loop)"


def test_the_reductions_bars_are_the_means_with_their_sds_cut_at_100_and_the_bound(tmp_path, monkeypatch):
    """Roll RMS and MII bars at the summary's means, error bars of one SD whose upper arm stops at 100 %, a
    missing MII as no bar, and the clairvoyant bound's mean as a dotted line when the summary holds it."""
    from rhc.studies import figures

    shown = _capture(monkeypatch)
    summary = {"rhc": {"roll_rms_reduction_pct": 40.0, "roll_rms_reduction_pct_std": 5.0, "mii_reduction_pct": 97.0,
                       "mii_reduction_pct_std": 6.0, "bound_roll_rms_reduction_pct": 52.0},
               "notch": {"roll_rms_reduction_pct": 20.0, "roll_rms_reduction_pct_std": 2.0, "mii_reduction_pct": None,
                         "bound_roll_rms_reduction_pct": 48.0}}  # fewer realisations sailed: another mean
    figures.reductions_bar(summary, tmp_path / "r.png")
    ax = shown[0].axes[0]
    roll, mii = ax.containers[1], ax.containers[3]  # each bar call adds its error bars, then its bars
    assert [b.get_height() for b in roll] == [40.0, 20.0]
    assert mii[0].get_height() == 97.0 and np.isnan(mii[1].get_height())
    caps = {round(float(y), 9) for ln in ax.containers[2].lines[1] for y in ln.get_ydata()}
    assert {91.0, 100.0} <= caps  # 97 - 6 below, 100 above (not 103)
    dotted = [ln for ln in ax.get_lines() if ln.get_linestyle() == ":"]
    assert len(dotted) == 1 and dotted[0].get_ydata()[0] == 50.0  # the mean of the controllers' bounds
    shown.clear()
    del summary["rhc"]["bound_roll_rms_reduction_pct"]
    figures.reductions_bar(summary, tmp_path / "r.png")
    assert not [ln for ln in shown[0].axes[0].get_lines() if ln.get_linestyle() == ":"]


def test_the_thesis_grid_figure_sets_each_designs_cells_through_our_hull_against_the_tables(tmp_path, monkeypatch):
    """One panel per design; each point is a cell's printed "RMS" figure (x) against its variance reduction
    through our hull (y), marked by heading; the title says so."""
    from rhc.studies import figures

    shown = _capture(monkeypatch)
    grid = [{"heading": h, **{n: {"hull_var_pct": 10.0 * i + k, "thesis_rms_pct": 20.0 * i + k}
                              for k, n in enumerate(("cheap", "notch", "double-notch"))}}
            for i, h in enumerate(("quartering", "beam", "bow", "head"))]
    figures.thesis_grid(grid, tmp_path / "g.png")
    fig = shown[0]
    assert "through our hull" in fig._suptitle.get_text()
    for k, ax in enumerate(fig.axes[:3]):
        points = np.vstack([c.get_offsets() for c in ax.collections])
        np.testing.assert_array_equal(points, [[20.0 * i + k, 10.0 * i + k] for i in range(4)])
        assert [c.get_label() for c in ax.collections] == ["quartering", "beam", "bow", "head"]


def test_the_operability_polar_colours_the_roll_and_counts_the_operable_share(tmp_path, monkeypatch):
    """Per controller and sea, the first row colours each cell (mirrored to starboard) by its roll RMS on one
    scale for all, the second marks operable cells green and the rest red, titled with their share by hand."""
    from rhc.studies import figures

    shown = _capture(monkeypatch)
    cells = [{"controller": name, "hs_m": 2.5, "heading_deg": h, "speed_kn": v, "roll_rms_deg": r,
              "operable": r <= 4.0}
             for name, scale in (("open", 1.0), ("rhc", 0.5))
             for h, v, r in ((0.0, 10.0, 2.0 * scale), (90.0, 10.0, 6.0 * scale), (180.0, 15.0, 5.0 * scale))]
    figures.operability_polar(cells, tmp_path / "p.png", 4.0)
    polar = [ax for ax in shown[0].axes if ax.name == "polar"]
    assert [ax.get_title() for ax in polar] == ["open: roll RMS [deg], Hs 2.5 m", "rhc: roll RMS [deg], Hs 2.5 m",
                                                "open: operable cells (33 %), Hs 2.5 m",
                                                "rhc: operable cells (100 %), Hs 2.5 m"]
    colour = polar[0].collections[0]
    np.testing.assert_allclose(colour.get_offsets()[:, 0], np.radians([0, 90, 180, 360, 270, 180]), atol=1e-12)
    np.testing.assert_array_equal(colour.get_array(), [2.0, 6.0, 5.0, 2.0, 6.0, 5.0])
    assert colour.get_clim() == (0, 6.0) and polar[1].collections[0].get_clim() == (0, 6.0)
    green, red = polar[2].collections
    assert (len(green.get_offsets()), len(red.get_offsets())) == (2, 4)
    legend = polar[2].get_legend()
    assert [t.get_text() for t in legend.get_texts()] == ["operable", "not operable"]
    # Anchored below and left of its polar, clear of the dial: (-0.25, -0.2) in the axes' fraction.
    anchor = legend.get_bbox_to_anchor()
    np.testing.assert_allclose((anchor.x0, anchor.y0), polar[2].transAxes.transform((-0.25, -0.2)), atol=1e-9)
