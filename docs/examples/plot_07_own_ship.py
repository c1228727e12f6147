"""
Your own ship
=============

A naval architect who wants to know whether rudder roll stabilisation would work for *their* ship has its main
particulars, a stability booklet and perhaps some model tests, not a Python model. ``plant.hulls.LinearHull``
is the template that turns those numbers into a hull of the package's :class:`plant.hulls.interface.Vessel` interface: a
linear sway-roll-yaw model with a rudder, a first-order servo and the long-wave roll moment of the waves,
every coefficient a field with its unit and, where it is left out, a regression from the main particulars
(Clarke's manoeuvring derivatives [Clarke1983], the IMO effective wave slope [IMO2008]).

Here we write a 70 m offshore patrol vessel from its numbers, check it, see which settings follow from it,
sail it, and save it as a file that ``rrs`` sails.
"""

# %%
# The numbers
# -----------
# Main particulars from the general arrangement, GM and KG from the stability booklet for the loading
# condition, the roll damping ratio from a roll-decay test, the steering gear's data sheet for the rudder.
# Everything is SI with angles in radians and speeds in m/s (``rrs --speed`` is in knots); ``DEG`` converts at
# the edge. What is not given (the roll radius of gyration, the manoeuvring derivatives, the rudder's position)
# is estimated from the main particulars. A booklet's displacement gives the block coefficient,
# ``Delta / (rho L B T)``, and its roll period the radius of gyration, ``plant.roll_gyradius_for_period(T, GM)``.
#
# The rudder's two numbers decide how much roll it can take out, so take them with care: ``aspect_ratio`` is
# the *effective* one, span^2 / area doubled when the rudder's root sits close under the hull (which acts as a
# mirror plane; a spade rudder with a gap takes about the geometric one); ``slipstream`` is the flow speed at
# the rudder over the ship's speed: 1 for a rudder outside the propeller race, 1.1-1.4 for one behind a
# propeller (this OPV's twin rudders sit in their propellers' races). Both are recorded in ``rrs``'s JSON
# (``config.vessel_parameters.rudder``). ``deck_point`` is where the
# motion induced interruptions are counted, ``(x, z)`` from G in m, z down (so 7 m up is -7).
import os
import tempfile
import textwrap

import matplotlib.pyplot as plt
import numpy as np

from plant import check_vessel
from plant.hulls import LinearHull, TemplateRudder
from plant.scenarios import scenario
from plant.units import DEG, KNOT
from rhc import hull_settings
from rhc.studies.cli import main as rrs
from rhc.studies.experiment import ExperimentConfig, Realisation
from rhc.studies.limits import clairvoyant_bound

QUICK = os.environ.get("RRS_DOCS_QUICK") == "1"
opv = LinearHull(
    name="opv70", length=70.0, beam=11.0, draught=3.4, block_coefficient=0.52, GM=1.0, KG=5.0,
    speed_range=(3.0, 10.0),                       # m/s over which the coefficients hold
    roll_damping=0.07, roll_added_inertia=0.2,     # roll-decay test; seakeeping code
    rudder=TemplateRudder(area=6.0, aspect_ratio=1.6, slipstream=1.2),    # twin rudders together
    max_angle=35 * DEG, max_rate=12 * DEG, servo_time_constant=0.3,       # steering gear
    deck_point=(8.0, -7.0),                        # where MII are counted: the bridge, 8 m forward of G, 7 m up
    source="an OPV's preliminary design numbers",
)
print(f"displacement {opv.displacement:.0f} m^3, restoring {opv.restoring / 1e6:.1f} MN m/rad, "
      f"rudder lift slope {opv.rudder.lift_slope:.2f} per rad")

# %%
# Checking it
# -----------
# ``check_vessel`` runs the checks a stabiliser needs at a speed: the ship holds its speed, rolls with a
# period and damping of a ship, heels first away from the turn and then into its steady heel (the inverse
# response a rudder below G gives), can be steered, and follows the slope of a long wave. It returns what it
# measured, or raises naming the quantity that is wrong and what was expected.
checks = check_vessel(opv, None, 15 * KNOT)
print(f"roll period {checks['roll_period']:.2f} s, damping {checks['roll_damping']:.3f}, first / steady heel "
      f"per rudder angle {checks['first_heel_deg_per_deg']:.3f} / {checks['steady_heel_deg_per_deg']:.3f}")
try:
    check_vessel(LinearHull(GM=-0.2), None, 7.0)
except ValueError as exc:
    print("refused:", exc)

# %%
# What follows from the hull
# --------------------------
# The controller works on the roll resonance, so its time scales come from the roll period
# (:mod:`rhc.settings`): the horizon spans 0.45 roll periods, the :term:`load model` remembers 1.5 of them,
# the open-loop identification lasts 36. The naval vessel rolls in 5.5 s; this ship nearly twice as slowly, so
# its horizon and load model are about twice as long.
settings = hull_settings(opv, None, 15 * KNOT)
print(f"horizon N = {settings.horizon} ({settings.horizon * settings.Ts:g} s), load model AR({settings.load_order}), "
      f"identification {settings.identification_time:g} s, warm-up {settings.warm_up:g} s")

# %%
# Sailing it
# ----------
# Case A's sea (beam, Hs 2.5 m, T1 7.5 s) at 15 kn: the open loop (course autopilot only), the RHC, the best
# comparator of the thesis [Macovez2008], and the :term:`clairvoyant bound` of what any rudder sequence within
# the bounds could do knowing the waves. The controller takes the hull's own rudder limits. A hull rolls most
# in seas whose encounter period is near its roll period: for a slower-rolling ship than this one, a longer
# period (``rrs run --period``) is the sea to study. The template's waves act on the roll only (no wave sway
# force or yaw moment), so its yaw figures are those of a ship the waves do not turn.
cfg = ExperimentConfig(scenario=scenario("A"), vessel=opv, duration=100.0 if QUICK else 300.0)
real = Realisation(cfg, seed=0)
for name in ("open", "rhc", "double-notch"):
    real.evaluate(name)
bound = clairvoyant_bound(real).reduction_pct
for name in ("rhc", "double-notch"):
    m = real.measures(name)
    print(f"{name:>12}: roll RMS {np.degrees(m.roll_rms):.2f} deg against {np.degrees(m.roll_rms_open):.2f} open "
          f"loop, -{m.roll_rms_reduction_pct:.0f} % ({100 * m.roll_rms_reduction_pct / bound:.0f} % of the "
          f"{bound:.0f} % bound), largest rudder rate {np.degrees(m.max_abs_rudder_rate):.1f} deg/s")

# %%
# The figure: roll and rudder of the open loop and the RHC on the same waves. The rudder never leaves the
# steering gear's 35 deg and 12 deg/s.
fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
for name in ("open", "rhc"):
    r = real.results[name]
    ax1.plot(r.t, np.degrees(r.roll), lw=0.8, label=name)
    ax2.plot(r.t, np.degrees(r.delta), lw=0.8, label=name)
ax1.set_ylabel("roll [deg]")
ax2.set_ylabel("rudder [deg]")
ax2.set_xlabel("time [s]")
ax1.legend()
fig.tight_layout()

# %%
# A hull file for ``rrs``
# -----------------------
# For the command line the hull is one file: a subclass of the template whose defaults are the ship's numbers
# (a hull is built with no arguments), decorated with ``@dataclass`` and with a ``name`` of its own (the template
# refuses a subclass without either: its values would silently be the template's). A ``speed_range`` whose top
# is beyond Froude number 0.45 is warned of: it is in m/s, not knots. It needs nothing of the package but the
# template, and ``rrs`` loads it by its path. ``rrs vessels --check`` runs the checks; ``rrs run --vessel
# opv70.py:OPV70`` sails it, checking it first. A hull that is directionally unstable at the speed (a real pole
# in the right half plane of its rudder-to-roll plant) has no thesis comparators: ``rrs run`` leaves them out
# with a note.
source = textwrap.dedent('''
    from dataclasses import dataclass, field
    from math import radians

    from plant.hulls import LinearHull, TemplateRudder


    @dataclass(frozen=True)
    class OPV70(LinearHull):
        name: str = "opv70"
        length: float = 70.0
        beam: float = 11.0
        draught: float = 3.4
        block_coefficient: float = 0.52
        GM: float = 1.0
        KG: float = 5.0
        speed_range: tuple = (3.0, 10.0)  # m/s
        roll_damping: float = 0.07
        rudder: TemplateRudder = field(default_factory=lambda: TemplateRudder(6.0, 1.6, 1.2))
        max_angle: float = radians(35)
        max_rate: float = radians(12)  # rad/s
        servo_time_constant: float = 0.3  # s
        deck_point: tuple = (8.0, -7.0)  # m from G, z down: the bridge
        source: str = "an OPV's preliminary design numbers"
''')
folder = tempfile.mkdtemp()
path = os.path.join(folder, "opv70.py")
with open(path, "w") as fh:
    fh.write(source)
status = rrs(["vessels", "--check", f"{path}:OPV70", "--speed", "15"])
print("rrs vessels --check: exit status", status)

# %%
# What to try next
# ----------------
# - Put your own numbers into the class above and run ``rrs vessels --check myship.py:MyShip``, then
#   ``rrs run --vessel myship.py:MyShip --bound`` for the table beside the clairvoyant bound.
# - Replace ``wave_gain`` with your seakeeping code's force transfer functions, or give ``derivatives`` from
#   planar-motion model tests.
# - Try ``--speed`` across the hull's range and ``--heading`` off the beam; ``--load-order`` and ``--horizon``
#   override what follows from the hull, and the line under the table says what was used.
# - The settings' measurements on hulls of 5-29 s are on :doc:`/results_hulls`.
