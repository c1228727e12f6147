"""The settings that follow the hull: every time scale of the pipeline, derived from the roll period.

A rudder roll stabiliser works on the hull's roll resonance, so the hull's natural roll period ``T``
(``plant.hulls.linearize.roll_mode`` at the speed; ``P = T / Ts`` control periods) sets every window and length
of the pipeline. The rules, and where each one lives:

========================  =====================================================  ==============================
setting                   rule                                                   naval vessel (T = 5.5 s)
========================  =====================================================  ==============================
RHC horizon ``N``         ``round(HORIZON_PERIODS P)``, at least 1               10 (2.5 s, N of [DeDona2004])
horizon with a heading    ``max(N, HEADING_HORIZON)``: the heading answers the   30
limit                     rudder within the encounter period of quartering seas
                          (about 15 s in case B), a property of the sea
load model's AR order     ``ceil(ORDER_PERIODS P)`` within ``MIN_ORDER`` ..      33
                          ``MAX_AUTO_ORDER`` (``estimation.load_filter
                          .derived_order``, which ``order="auto"`` uses)
open-loop identification  ``IDENTIFICATION_PERIODS`` roll periods, to 100 s      200 s
filter warm-up at the     ``WARM_UP_PERIODS`` roll periods, to 10 s              60 s
hand-over                 (``rhc.adaptive``, as at a re-identification)
RHC weights               ``rhc.studies.experiment.hull_weights``: scaled by
                          the roll frequency and the rudder's roll authority
comparators               ``rhc.studies.experiment.make_comparator``: the
                          designs' [Macovez2008] frequencies scaled to the roll
========================  =====================================================  ==============================

Why the horizon: the RHC must see the roll answer a rudder move and the wave load build up over about half a
roll period; a fixed number of samples is half a period on the hull it was chosen on and a quarter on a hull
rolling twice as slowly. Why the load order: the load model must forecast the sea's content near the hull's
resonance over that horizon, which needs an AR memory of about a roll period (``estimation.load_filter``
gives the measurements). ``benchmarks/hull_generality.py`` sails hulls of 5-29 s with these settings and
without them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from estimation.load_filter import MAX_AUTO_ORDER, MIN_ORDER, ORDER_PERIODS, order_for_period
from plant.hulls.linearize import roll_mode
from plant.units import check_positive
from rhc.adaptive import WARM_UP_PERIODS

# The horizon in roll periods: the slides' N = 10 (2.5 s) on the naval vessel (5.5 s), where a longer one gains
# at most a point without a preview (case B, former settings: 50.6 % at N = 30 against 49.6 % at N = 10); on
# the 135 m frigate (12.8 s, AR(48), seeds 0-2) N = 23 and 30 gave 38.1 and 38.5 %, while 10 samples there are
# a fifth of a period (``benchmarks/hull_generality.py`` sails both).
HORIZON_PERIODS = 0.45
# The horizon with a heading limit, in samples (the sea's time scale, not the hull's): over 20 case-B
# realisations (``benchmarks/heading_limit.py``) a 5 deg limit held to 5.5 deg in 4 with N = 10 and with
# N = 30 in 17 (in all 20 with the bound tightened by the forecast's uncertainty,
# ``RHCController.heading_margin``); on 4 of them N = 20 reached 5.61 deg and N = 40 was no better than 30.
HEADING_HORIZON = 30
# Open-loop identification in roll periods: chosen on the naval vessel (identification 100 / 200 / 400 s, case A
# seeds 0-5: 37.6 / 39.1 / 39.4 % roll RMS reduction), 1000 s for the container ship (29 s).
IDENTIFICATION_PERIODS = 36


@dataclass(frozen=True)
class HullSettings:
    """The horizon, load order and windows derived from a roll period by the rules of ``rhc.settings``.

    Attributes
    ----------
    roll_period : float
        The hull's natural roll period ``T`` (s).
    Ts : float
        Control period (s).
    horizon : int
        RHC horizon ``N`` without a heading limit (samples).
    heading_horizon : int
        RHC horizon with a heading limit (samples).
    load_order : int
        AR order of each wave load (``estimation.load_filter.derived_order``).
    identification_time : float
        Open-loop identification (s).
    warm_up : float
        The augmented filter's warm-up over the end of the identification record (s).
    """

    roll_period: float
    Ts: float
    horizon: int
    heading_horizon: int
    load_order: int
    identification_time: float
    warm_up: float

    @classmethod
    def from_roll_period(cls, roll_period: float, Ts: float = 0.25) -> HullSettings:
        """The settings of a hull whose natural roll period is ``roll_period`` (s), controlled every ``Ts`` s."""
        T = check_positive("roll_period", roll_period, "s")
        Ts = check_positive("Ts", Ts, "s")
        P = T / Ts
        N = max(1, round(HORIZON_PERIODS * P))
        identification = max(100.0, 100.0 * round(IDENTIFICATION_PERIODS * T / 100.0))
        return cls(roll_period=T, Ts=Ts, horizon=N, heading_horizon=max(N, HEADING_HORIZON),
                   load_order=order_for_period(P),
                   identification_time=identification,
                   warm_up=min(identification, max(10.0, 10.0 * round(WARM_UP_PERIODS * T / 10.0))))

    def explain(self) -> dict[str, str]:
        """The rule behind each setting, in words (for tables and the JSON)."""
        P = self.roll_period / self.Ts
        return {
            "horizon": f"{HORIZON_PERIODS:g} roll periods",
            "heading_horizon": f"the larger of {HORIZON_PERIODS:g} roll periods and {HEADING_HORIZON} samples",
            "load_order": f"{ORDER_PERIODS:g} roll periods of {P:.1f} samples, within {MIN_ORDER}..{MAX_AUTO_ORDER}",
            "identification_time": f"{IDENTIFICATION_PERIODS} roll periods, rounded to 100 s, at least 100 s",
            "warm_up": f"{WARM_UP_PERIODS} roll periods, rounded to 10 s, at least 10 s",
        }


def hull_settings(vessel, rudder=None, speed: float | None = None, Ts: float = 0.25) -> HullSettings:
    """The horizon, load order and windows that follow a hull's roll period at a speed (``rhc.settings``).

    Parameters
    ----------
    vessel : plant.hulls.interface.Vessel
        The hull.
    rudder : optional
        Its rudder (default ``vessel.default_rudder()``).
    speed : float, optional
        Speed (m/s) within ``vessel.speed_range`` (default mid-range).
    Ts : float
        Control period (s).

    Returns
    -------
    HullSettings
        Derived from the roll period ``2 pi / omega_n`` of ``plant.hulls.linearize.roll_mode``.
    """
    from plant.hulls.interface import check_speed

    rudder = vessel.default_rudder() if rudder is None else rudder
    speed = check_speed(vessel, 0.5 * sum(vessel.speed_range) if speed is None else speed)
    return HullSettings.from_roll_period(2 * math.pi / roll_mode(vessel, rudder, speed)[0], Ts)
