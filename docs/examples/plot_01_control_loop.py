"""
The controller in a real control loop
=====================================

The stabiliser's life on a ship: with the stabiliser off, log the motions and the autopilot's rudder for a
few minutes; identify the sea's wave-load filters from that record through the hull model; build the
receding-horizon controller on them; then, every 0.25 s, hand it the measurement ``y = [p, r, phi, psi]``
(rad/s, rad) and apply the rudder command it returns. Here the simulator stands in for the ship.
"""

# %%
# The ship and its sensors
# ------------------------
# The controller needs three things from the ship side: the hull model (here the naval vessel of
# [BlankeChristensen1993] with its default rudder, at 15 kn), and the covariance of the sensors' noise, which
# its Kalman filter weighs the measurements by.

import os

import matplotlib.pyplot as plt
import numpy as np

from estimation import LoadFilterEstimator
from plant import NavalVessel, Rudder, Sensors
from rhc import AugmentedModel, RHCController
from rhc.model import ship_load_model
from rhc.studies.experiment import ExperimentConfig, Realisation

QUICK = os.environ.get("RRS_DOCS_QUICK") == "1"
vessel, rudder, speed = NavalVessel(), Rudder(), 7.717  # m/s (15 kn)
R = Sensors().covariance  # sensor noise of y = [p, r, phi, psi]

# %%
# 1. The record of the identification phase
# -----------------------------------------
# With the stabiliser off (course autopilot only) the ship logs 200 s of ``y`` every 0.25 s and the rudder
# commands applied. Here a simulated record, realisation 0 of case A (beam seas), stands in for the ship's
# logger.
real = Realisation(ExperimentConfig(duration=60.0 if QUICK else 300.0), seed=0)
y_open, u_open = real.ident.y, real.ident.command

# %%
# 2. Identification and design
# ----------------------------
# The wave roll and yaw moments are reconstructed from the record through the hull model and an
# autoregressive :term:`shaping filter` is fitted to each: the :term:`load model`. The controller is built on
# the hull and that filter (the hull's own rudder limits, 25 deg and 20 deg/s, which the model carries;
# Ts = 0.25 s, :term:`horizon` N = 10). The :term:`hand-over` (``warm_start``) runs its Kalman filter over 60 s
# of record, so that its gate screens the first live measurement, and takes the last open-loop command as the
# previous one. Here it comes 2 s before the record ends, so that the record's last 2 s can stand in for the
# measurements that follow it.
#
# These pieces are built by hand to show them, with the naval vessel's settings (N = 10, the default weights,
# a 60 s warm-up, no servo state). On another hull those are the wrong settings: there
# ``rhc.studies.record.controller_from_record(ExperimentConfig(vessel=..., scenario=...), record)`` builds
# the same controller with the horizon, load model, windows, weights and servo state that follow the hull
# (``rhc.settings``), as ``rrs`` and the README do.
Ac, Bc, Ec = ship_load_model(vessel, rudder, speed, yaw=True)
est = LoadFilterEstimator(Ac, Bc, Ec, R).fit(y_open, u_open)
model = AugmentedModel.for_ship_load(vessel, rudder, speed, est.stable_A_d(), orders=est.orders)
ctrl = RHCController(model, est.augmented_process_noise(), R, horizon=10)
ctrl.warm_start(y_open[-248:-8], u_open[-248:-8])

# %%
# 3. The loop
# -----------
# Every 0.25 s: measurement in, rudder command (rad) out. ``psi_ref`` is the course to keep; a NaN in ``y``
# is a dropout, which the filter skips. The measurements fed here are the record's last 2 s, the ones that
# followed the hand-over (on the ship, the rudder would from then on be the RHC's, not the record's).
for y in y_open[-8:]:
    delta = ctrl.step(y, psi_ref=0.0)
    print(f"{np.degrees(delta):6.2f} deg  ({ctrl.telemetry.status})")

# %%
# Closing the loop on the simulated ship
# --------------------------------------
# The same controller, handed over again, now sails the rest of the realisation on the simulated ship, and
# the autopilot alone sails the same waves with the same sensor noise. The line printed is the
# :term:`RMS reduction` of roll between the two and whether the rudder ever left its bounds.
ctrl.warm_start(y_open[-240:], u_open[-240:])
closed = real.run_controller(ctrl, "rhc", {"controller": "rhc"})
open_loop = real.evaluate("open")
m = real.measures("rhc")
print(f"roll RMS {np.degrees(m.roll_rms):.2f} deg against {np.degrees(m.roll_rms_open):.2f} deg open loop "
      f"({m.roll_rms_reduction_pct:.1f} % less); rudder within 25 deg and 20 deg/s: {m.bound_violations == 0}")

# %%
# The figure: roll with the autopilot only and with the RHC (top), and the rudder the RHC commanded
# (bottom). The rudder works hardest where the waves' roll builds up, and stays within 25 deg.
fig, ax = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
ax[0].plot(open_loop.t, np.degrees(open_loop.roll), lw=0.8, label="autopilot only")
ax[0].plot(closed.t, np.degrees(closed.roll), lw=0.8, label="RHC")
ax[0].set_ylabel("roll [deg]")
ax[0].legend(loc="upper right")
ax[1].plot(closed.t, np.degrees(closed.delta), lw=0.8, color="C1")
ax[1].set_ylabel("rudder [deg]")
ax[1].set_xlabel("time [s]")
fig.tight_layout()

# %%
# What to try next
# ----------------
# - Pass ``heading_limit=np.radians(5)`` to ``RHCController`` and compare the heading: see
#   :doc:`plot_05_heading_limit`.
# - Replace ``NavalVessel()`` by ``load_vessel("container")`` and its scenario S1: see :doc:`plot_07_own_ship`.
# - Put NaN into some of the ``y`` fed to ``ctrl.step`` and read ``ctrl.fault_counts``: see
#   :doc:`plot_06_faults`.
