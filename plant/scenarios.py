"""Named sailing scenarios of the thesis and the slides ([Macovez2008], [DeDona2004]).

- Slides cases (page 41), for the naval vessel, all at 15 kn = 7.717 m/s with an ITTC sea:
  A beam (90 deg), Hs 2.5 m, T1 7.5 s; B quartering (45 deg), Hs 2.5 m, T1 7.5 s;
  C bow (135 deg), Hs 4 m, T1 9.5 s; and M (moderate), A with Hs 1.5 m.
- Container-ship cases ([SonNomoto1981]). With a 29 s roll period only long swell met from the stern
  quarter rolls this hull: the encounter frequency ``w - w^2 U cos(chi) / g`` of a 22-24 s swell falls on its
  roll resonance (0.22 rad/s), and the long wave's slope is hardly averaged over the 175 m hull
  (``sinc(k L cos(chi) / 2)`` about 0.97). Beam seas of T1 8-12 s roll it by a few tenths of a degree, and
  even in these heavy swells its open loop rolls 1.5-2 deg RMS (the nonlinear hull over 300 s rolls about 0.8
  times the linear prediction of ``plant.sea.wave_response.roll_variance``, 1.96 and 2.0 deg):
  S1 old swell, JONSWAP Hs 6 m, Tp 24 s, gamma 5, 45 deg from the stern, at 7.0 m/s (its MSS design speed);
  S2 a younger swell, JONSWAP Hs 7 m, Tp 22 s, gamma 3.3, 50 deg, at 9.0 m/s.
- The thesis grid (tables 5.1-6.6): 8 m/s, wave periods 6, 8, 10 s, quartering / beam / bow / head,
  with the wave-induced roll modelled as the second-order output disturbance of thesis eq. 3.13,
  ``H(s) = 2 lambda w0 sigma s / (s^2 + 2 lambda w0 s + w0^2)``, ``lambda = 0.25``, ``w0`` the encounter
  frequency of the wave period (thesis eq. 3.19).

Sources: MSS [MSS2004], the ITTC spectrum [ITTC1978], JONSWAP [Hasselmann1973].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control

from plant.sea.seaway import SeaState, encounter_frequency
from plant.sea.spectra import ITTC_TP_OVER_T1
from plant.units import DEG, knots_to_ms

#: The slides' service speed, 15 kn = 7.717 m/s (cases A, B, C, M).
SERVICE_SPEED = knots_to_ms(15.0)


@dataclass(frozen=True)
class Scenario:
    """A sea state met at a ship speed; ``vessel`` names the hull it was chosen for (any hull can sail it).

    Attributes
    ----------
    name : str
    sea : SeaState
        Hs (m), T1 (s), heading (rad: 0 following, pi / 2 beam, pi head seas) and spectrum.
    speed : float
        Ship speed (m/s; ``rrs --speed`` is in knots: ``plant.units.knots_to_ms``).
    vessel : str
        The hull the scenario was chosen for (``"naval"``, ``"container"``).
    """

    name: str
    sea: SeaState
    speed: float
    vessel: str = "naval"


# JONSWAP swells: T1 from the peak period by the ITTC ratio (SeaState uses tp itself).
_S1 = SeaState(6.0, 24.0 / ITTC_TP_OVER_T1, 45 * DEG, "jonswap", 5.0, 24.0)
_S2 = SeaState(7.0, 22.0 / ITTC_TP_OVER_T1, 50 * DEG, "jonswap", 3.3, 22.0)

#: The named scenarios by name: A, B, C, M (naval vessel) and S1, S2 (container ship); module docstring.
SCENARIOS: dict[str, Scenario] = {
    "A": Scenario("A", SeaState(2.5, 7.5, 90 * DEG), SERVICE_SPEED),
    "B": Scenario("B", SeaState(2.5, 7.5, 45 * DEG), SERVICE_SPEED),
    "C": Scenario("C", SeaState(4.0, 9.5, 135 * DEG), SERVICE_SPEED),
    "M": Scenario("M", SeaState(1.5, 7.5, 90 * DEG), SERVICE_SPEED),
    "S1": Scenario("S1", _S1, 7.0, "container"),
    "S2": Scenario("S2", _S2, 9.0, "container"),
}


def default_scenario(vessel: str) -> str:
    """The first named scenario chosen for the hull ``vessel`` (``"A"`` for the naval vessel and any other)."""
    return next((name for name, sc in SCENARIOS.items() if sc.vessel == vessel), "A")


def scenario(name: str) -> Scenario:
    """The named scenario ``"A"``, ``"B"``, ``"C"``, ``"M"`` (naval vessel) or ``"S1"``, ``"S2"`` (container)."""
    try:
        return SCENARIOS[name.upper()]
    except (KeyError, AttributeError):
        raise ValueError(f"scenario must be one of {sorted(SCENARIOS)}, got {name!r}") from None


THESIS_SPEED = 8.0
THESIS_PERIODS = (6.0, 8.0, 10.0)
THESIS_HEADINGS = {"quartering": 45 * DEG, "beam": 90 * DEG, "bow": 135 * DEG, "head": 180 * DEG}
THESIS_LAMBDA = 0.25


@dataclass(frozen=True)
class ThesisCase:
    """One cell of the thesis grid: wave period, heading and the disturbance filter of its equation 3.13."""

    period: float
    heading_name: str
    heading: float
    omega_e: float
    damping: float = THESIS_LAMBDA

    def disturbance_filter(self, sigma: float = 1.0) -> control.TransferFunction:
        """Thesis eq. 3.13 with ``w0 = omega_e`` (``disturbance_filter``)."""
        return disturbance_filter(self.omega_e, self.damping, sigma)


def disturbance_filter(w0: float, damping: float, sigma: float = 1.0) -> control.TransferFunction:
    """``H(s) = 2 lambda w0 sigma s / (s^2 + 2 lambda w0 s + w0^2)`` (thesis eq. 3.13)."""
    return control.tf([2 * damping * w0 * sigma, 0.0], [1.0, 2 * damping * w0, w0 * w0])


def thesis_grid() -> list[ThesisCase]:
    """The 12 cells of thesis tables 5.1-6.6 (periods 6/8/10 s x four headings at 8 m/s)."""
    cases = []
    for period in THESIS_PERIODS:
        w = 2 * math.pi / period
        for name, chi in THESIS_HEADINGS.items():
            we = float(encounter_frequency(w, THESIS_SPEED, chi))
            cases.append(ThesisCase(period, name, chi, we))
    return cases
