"""The slides' simulation procedure for one realisation (slides pages 15-23 and 39-44 [DeDona2004]).

1. Open-loop identification: the ship sails the realisation for ``identification_time`` (default 36 roll
   periods of the hull: 200 s for the naval vessel)
   with the stabiliser off and only the PD course autopilot on the rudder; the measured roll angle and rate
   of every 0.25 s feed the ``ShapingFilterEstimator`` (slides eq. (5)), and the whole record (measurements
   and commands) the ``LoadFilterEstimator`` of the load-disturbance model (each on first use).
2. Controller design: the augmented model (slides eq. (15)) from the linearised hull and the identified
   disturbance filter (``config.disturbance``: ``"load"``, the default, or the slides' ``"slides"``); the
   augmented Kalman filter's disturbance noise from the identification residuals; the RHC of slides eq. (16),
   handed over with the filter run over the last 60 s of the record (load model) or the slides' split of the
   last measurement. The comparators are designed on the hull's linearisation (or eq. 2.13).
3. Evaluation: from the state reached at the end of step 1, each controller sails the same realisation for
   ``duration`` (default 300 s) with the same sensor-noise sequence; the open-loop reference is the
   autopilot alone on the same realisation.

Every random draw (wave phases and frequencies, sensor noise) comes from ``numpy.random.SeedSequence(seed)``,
so a seed reproduces a run exactly, serially or in a process pool.

Sources: the thesis [Macovez2008].
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field, replace

import numpy as np
from scipy import linalg

from estimation.augmented_kf import AugmentedKalmanFilter
from estimation.forecast import roll_forecast_error
from estimation.load_filter import LoadFilterEstimator, order_for_record
from estimation.shaping_filter import ShapingFilterEstimator
from plant import seakeeping as sk
from plant.hulls.interface import Vessel, check_protocol, check_speed
from plant.hulls.interface import deck_point as hull_deck_point
from plant.hulls.linearize import roll_mode, rudder_authority, rudder_to_roll, thesis_rudder_to_roll
from plant.hulls.naval import NavalVessel
from plant.scenarios import Scenario, scenario
from plant.sea.seaway import WaveRealisation
from plant.sea.wave_loads import SeaChange, WaveLoads
from plant.sea.wave_response import encounter_roll_spectrum
from plant.sensors.motion import DEFAULT_NOISE_STD, FaultySensors, Sensors
from plant.sensors.preview import PREVIEW_KINDS
from plant.sensors.preview_sensors import ASSIMILATION_WINDOW
from plant.sensors.wave_radar import NOISE as RADAR_NOISE
from plant.sensors.wave_radar import RANGE as RADAR_RANGE
from plant.simulation import ShipSimulator, SimulationResult
from plant.units import DEG, check_positive
from rhc.adaptive import ReidentifyingRHC
from rhc.autopilot import CourseAutopilot
from rhc.comparators import DiscreteController, check_on_plant, thesis_design
from rhc.controller import HEADING_MARGIN, MEASUREMENT_LIMITS, RHCController
from rhc.cost import RHCWeights
from rhc.model import MEASUREMENTS, AugmentedModel, check_disturbance, load_columns, ship_load_model
from rhc.qp import check_horizon
from rhc.settings import HullSettings
from rhc.studies.latency import OnePeriodLate
from rhc.studies.preview_feed import PreviewFeed, make_preview_sensor

CONTROLLERS = ("open", "rhc", "cheap", "notch", "double-notch")
# Process noise of the ship part of the augmented filter, [v, p_c, r, phi_c, psi] per 0.25 s: it stands
# for the wave forces on sway and yaw and for the linear model's error on the nonlinear hull.
SHIP_PROCESS_NOISE = (1e-4, 1e-6, 1e-7, 1e-7, 1e-8)
# model_servo="auto" models the steering machinery's servo when its time constant is at least this many control
# periods. Container ship (1 s servo), seeds 0-3, mean roll RMS reduction with / without the servo in the model:
# S1 63.2 / 60.7 %, S2 53.9 / 48.0 % (with the naval vessel's unscaled weights it was the difference between
# 53 and 28 % on S1 seed 0). Naval vessel (0.1 s servo), seeds 0-19: A / B / C 38.9 / 49.6 / 39.7 % without,
# 39.5 / 51.6 / 40.5 % with; the default keeps it out there so that the naval vessel's published results stay
# as they are (``model_servo=True`` gives the gain).
SERVO_MODEL_MIN = 0.5
# Shortest open-loop identification: the shaping filters need a few wave periods of data (30 s = 120 samples).
IDENTIFICATION_MIN = 30.0
# yaw_load="auto" keeps the wave yaw moment in the load model when its 1-12 sample roll forecasts of the
# identification record beat the roll-only model's by at least 1 % (mean square error ratio yaw / roll-only
# at most this factor). With the hull-sized load order (``rhc.settings``) the ratios are, naval vessel seeds
# 0-5: A 0.90-0.98, B (0-3) 0.25-0.49, C 1.11-1.22; a hull with no wave yaw moment (the 135 m frigate of
# ``benchmarks/hulls``, seeds 0-2) 0.998-0.999, where the yaw load only doubles the filter. Case C, seeds
# 0-5, roll RMS reduction with / without the yaw load at AR(33): 38.7 / 42.8 % (AR(2) without: 40.5 %).
YAW_TOLERANCE = 0.99
YAW_SELECTION_STEPS = 12
# Longest window: the realisation's 1000 jittered components do not repeat within 30 min.
WINDOW_MAX = 1800.0
# A run whose roll exceeds this (rad) has diverged or capsized: its measures mean nothing and it is refused.
DIVERGED_ROLL = math.radians(60.0)
# The roll after a sea change is measured over the last this many seconds of the evaluation window (or from
# the change, if the window is shorter).
AFTER_CHANGE_WINDOW = 200.0


def hull_weights(vessel: Vessel, rudder, speed: float) -> RHCWeights:
    """The default ``RHCWeights`` carried over to a hull from the one they were tuned on (slides eq. (11)).

    The defaults were tuned on the naval vessel (``RHCWeights``); another hull keeps their balance: with
    ``s = omega_n / omega_ref`` (roll natural frequencies, ``plant.hulls.linearize.roll_mode``) and
    ``a = g / g_ref`` (rudder-to-roll gains at the roll resonance, ``rudder_authority``) of the hull and of the
    naval vessel at the same speed (clipped to the naval vessel's range),
    ``Qp -> Qp / s^2`` (a roll rate is ``omega_n`` times a roll angle), ``Sp -> Sp / s^4`` (a roll-rate step
    per sample is ``omega_n^2 Ts`` times one), ``R -> R a^2`` (a radian of rudder buys ``a`` radians of roll),
    ``Qphi`` and ``Qpsi`` unchanged. For the naval vessel ``s = a = 1``: the defaults themselves.
    """
    base = RHCWeights()
    ref, U_ref = _reference_hull(speed)
    s = hull_frequency_scale(vessel, rudder, speed)
    a = rudder_authority(vessel, rudder, speed) / rudder_authority(ref, ref.default_rudder(), U_ref)
    return replace(base, Qp=base.Qp / s**2, Sp=base.Sp / s**4, R=base.R * a**2)


def _reference_hull(speed: float):
    """The naval vessel, on which the published and this package's defaults were chosen, and ``speed`` clipped to
    its range."""
    from plant.hulls.naval import NavalVessel

    ref = NavalVessel()
    lo, hi = ref.speed_range
    return ref, min(max(speed, lo), hi)


def hull_frequency_scale(vessel: Vessel, rudder, speed: float) -> float:
    """``omega_n / omega_ref``: the hull's roll natural frequency over the naval vessel's at the same speed
    (``hull_weights``); 1 for the naval vessel."""
    ref, U_ref = _reference_hull(speed)
    return roll_mode(vessel, rudder, speed)[0] / roll_mode(ref, ref.default_rudder(), U_ref)[0]


def check_window(name: str, value, Ts: float, minimum: float = 0.0) -> float:
    """A time window (s): a whole number of samples ``Ts``, at least ``minimum`` and at most ``WINDOW_MAX``."""
    value = check_positive(name, value, "s")
    if value < minimum or value > WINDOW_MAX + 1e-9:
        raise ValueError(f"{name} must be between {minimum:g} s and {WINDOW_MAX:g} s, got {value:g} s")
    if abs(value / Ts - round(value / Ts)) > 1e-9:
        raise ValueError(f"{name} must be a whole multiple of Ts = {Ts:g} s, got {value:g} s")
    return value


@dataclass(frozen=True)
class ExperimentConfig:
    """Everything that defines a run except the seed.

    ``deck_point`` ``(x, z)`` (m) is where the MII and the lateral force are measured; None takes the hull's
    (``plant.hulls.interface.deck_point``).
    ``comparator_plant`` selects the plant the thesis controllers are designed on: ``"hull"`` (our hull's
    linearisation at the scenario speed, the default) or ``"thesis"`` (eq. 2.13). ``yaw_load`` (default
    "auto") gives the load-disturbance model the wave yaw moment as a second AR load beside the roll moment
    (``rhc.model``) when it forecasts the identification record's roll well enough (``YAW_TOLERANCE``); True
    always, False never (the roll-only load model). ``horizon`` None (the default) and ``load_order="auto"``
    (the default) follow the hull (``rhc.settings``: ``settings``, ``rhc_horizon``); ``identification_time``
    and the hand-over's ``warm_up`` too. ``iteration_budget`` None is the
    RHC's default budget (``RHCController``); a study has no wall-clock budget, so that it stays reproducible.
    ``heading_margin`` is the tightening of the heading limit (``RHCController.heading_margin``).

    ``preview`` gives the RHC a wave-load forecast (``rhc.studies.preview_feed``): ``"none"`` (default),
    ``"surrogate"`` (correlation ``preview_correlation``, ``plant.sensors.preview_sensors.SurrogatePreview``),
    ``"radar"`` (range cells ``preview_range`` m, elevation noise ``preview_noise`` of its SD,
    ``plant.sensors.wave_radar.RadarPreview``) or ``"exact"``; ``preview_window`` is the assimilation window (s) of
    the surrogate and the radar. ``preview_faults`` ``((kind, start, end), ...)`` fails the sensor over those
    seconds of the evaluation window (``plant.sensors.preview_sensors.PreviewFaults``).

    ``command_delay`` (0 or 1 periods) is the loop's latency: with 1, every controller's command takes effect
    one period after the measurement it was computed from (``rhc.studies.latency.OnePeriodLate``), as in
    libcosim's fixed-step loop, and the RHC predicts across that period (``RHCController.command_delay``).

    ``vessel`` is any hull of the ``plant.hulls.interface.Vessel`` interface (default the naval vessel) and
    ``rudder`` its rudder (None: ``vessel.default_rudder()``). ``rudder_limits = (max angle rad, max rate rad/s)``
    overrides the hull's steering-machinery limits and ``servo`` its servo time constant (s); ``u_max``, ``rate`` and
    ``servo_time_constant`` are the values in force. ``model_servo`` puts the servo's lag into the model the RHC
    predicts with (``rhc.model.ship_load_model``): True, False, or ``"auto"`` (default), when the time constant
    is at least half a control period (``SERVO_MODEL_MIN``): the container ship's 1 s servo, not the naval
    vessel's 0.1 s one.
    """

    scenario: Scenario = field(default_factory=lambda: scenario("A"))
    vessel: Vessel = field(default_factory=NavalVessel)
    rudder: object = None
    horizon: int | None = None
    weights: RHCWeights | None = None
    identification_time: float | None = None
    duration: float = 300.0
    Ts: float = 0.25
    dt: float = 0.125
    rudder_limits: tuple[float, float] | None = None
    servo: float | None = None
    model_servo: bool | str = "auto"
    wave_input: str = "force"
    n_components: int = 1000
    sensor_noise: tuple = DEFAULT_NOISE_STD
    ship_process_noise: tuple = SHIP_PROCESS_NOISE
    comparator_plant: str = "hull"
    deck_point: tuple | None = None
    solver: str = "auto"
    disturbance: str = "load"
    load_order: int | str = "auto"
    heading_limit: float | None = None
    heading_constraint: str = "soft"
    change_to: Scenario | None = None
    change_at: float | None = None
    reidentify: bool = False
    yaw_load: bool | str = "auto"
    iteration_budget: int | None = None
    heading_margin: float = HEADING_MARGIN
    preview: str = "none"
    preview_correlation: float = 0.93
    preview_range: tuple[float, float] = RADAR_RANGE
    preview_noise: float = RADAR_NOISE
    preview_window: float = ASSIMILATION_WINDOW
    preview_faults: tuple = ()
    command_delay: int = 0

    @property
    def rhc_horizon(self) -> int:
        """The RHC's horizon ``N``: ``horizon`` if given, else the hull's (``settings.horizon``, or
        ``settings.heading_horizon`` with a heading limit)."""
        if self.horizon is not None:
            return int(self.horizon)
        return self.settings.horizon if self.heading_limit is None else self.settings.heading_horizon

    @property
    def settings(self) -> HullSettings:
        """The settings derived from the hull's roll period at the scenario speed (``rhc.settings``)."""
        return HullSettings.from_roll_period(self.roll_period, self.Ts)

    def derived_settings(self) -> dict:
        """What follows the hull, as run: ``{setting: {"value", "given", "rule"}}`` for the horizon, the load
        order, the identification time, the warm-up, the RHC's weights and whether the servo is in its model
        (``given`` True where the config set it). Whether the yaw load enters is chosen on each realisation's
        record (``yaw_load="auto"``, ``choose_load_model``)."""
        s, rules = self.settings, self.settings.explain()
        limited = self.heading_limit is not None
        horizon_rule = rules["heading_horizon" if limited else "horizon"]
        samples = int(round(self.identification / self.Ts))
        order = order_for_record(s.load_order, samples) if self.load_order == "auto" else self.load_order
        order_rule, warm_rule = rules["load_order"], rules["warm_up"]
        if order != s.load_order and self.load_order == "auto":
            order_rule += (f"; lowered from AR({s.load_order}) to what the {self.identification:g} s record fits "
                           f"(10 q + 10 samples)")
        if self.warm_up < s.warm_up:
            warm_rule += f"; cut from {s.warm_up:g} s to the {self.identification:g} s identification"
        return {
            "roll_period_s": {"value": s.roll_period, "given": False,
                              "rule": "natural roll period of the hull's linearisation at the speed"},
            "horizon": {"value": self.rhc_horizon, "given": self.horizon is not None, "rule": horizon_rule},
            "load_order": {"value": order, "given": self.load_order != "auto", "rule": order_rule},
            "identification_s": {"value": self.identification, "given": self.identification_time is not None,
                                 "rule": rules["identification_time"]},
            "warm_up_s": {"value": self.warm_up, "given": False, "rule": warm_rule},
            "weights": {"value": asdict(self.rhc_weights), "given": self.weights is not None,
                        "rule": "the naval vessel's defaults scaled by the hull's roll frequency and rudder "
                                "authority (hull_weights)"},
            "servo_in_model": {"value": self.model_servo_time_constant > 0, "given": self.model_servo != "auto",
                               "rule": f"there when the servo's time constant ({self.servo_time_constant:g} s) is "
                                       f"at least {SERVO_MODEL_MIN * self.Ts:g} s, half a period"},
        }

    @property
    def roll_period(self) -> float:
        """The hull's natural roll period at the scenario speed (s; ``plant.hulls.linearize.roll_mode``)."""
        return 2 * math.pi / roll_mode(self.vessel, self.rudder, self.scenario.speed)[0]

    @property
    def identification(self) -> float:
        """The open-loop identification time in force (s): ``identification_time``, or the hull's
        (``settings.identification_time``)."""
        if self.identification_time is not None:
            return float(self.identification_time)
        return self.settings.identification_time

    @property
    def warm_up(self) -> float:
        """The augmented filter's warm-up over the end of the identification record (s): the hull's
        (``settings.warm_up``), at most the identification time."""
        return min(self.identification, self.settings.warm_up)

    @property
    def rhc_weights(self) -> RHCWeights:
        """The RHC's weights in force: ``weights``, or the defaults scaled to the hull (``hull_weights``)."""
        return self.weights if self.weights is not None else hull_weights(self.vessel, self.rudder,
                                                                          self.scenario.speed)

    @property
    def u_max(self) -> float:
        """The rudder's magnitude limit in force (rad): ``rudder_limits[0]`` or the hull's own."""
        return float(self.rudder_limits[0]) if self.rudder_limits is not None else self.vessel.machinery()["max_angle"]

    @property
    def rate(self) -> float:
        """The rudder's rate limit in force (rad/s): ``rudder_limits[1]`` or the hull's own."""
        return float(self.rudder_limits[1]) if self.rudder_limits is not None else self.vessel.machinery()["max_rate"]

    @property
    def servo_time_constant(self) -> float:
        """The steering machinery's servo time constant in force (s): ``servo`` or the hull's own."""
        return float(self.servo) if self.servo is not None else float(self.vessel.machinery()["time_constant"])

    @property
    def machinery(self) -> dict:
        """Keyword arguments of ``plant.rudder.RudderMachinery`` for the simulated steering machinery."""
        return {"max_angle": self.u_max, "max_rate": self.rate, "time_constant": self.servo_time_constant}

    @property
    def model_servo_time_constant(self) -> float:
        """The servo time constant of the RHC's prediction model (0: none), by ``model_servo``."""
        T = self.servo_time_constant
        on = T >= SERVO_MODEL_MIN * self.Ts if self.model_servo == "auto" else bool(self.model_servo)
        return T if on else 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.scenario, Scenario):
            raise TypeError(f"scenario must be a plant.scenarios.Scenario (e.g. scenario('A')), got "
                            f"{type(self.scenario).__name__} {self.scenario!r}")
        check_protocol(self.vessel)
        if self.rudder is None:
            object.__setattr__(self, "rudder", self.vessel.default_rudder())
        elif type(self.rudder) is not type(self.vessel.default_rudder()):
            raise ValueError(f"rudder is a {type(self.rudder).__name__}, not a rudder of the {self.vessel.name} "
                             f"({type(self.vessel.default_rudder()).__name__}); give rudder=None for its own")
        check_speed(self.vessel, self.scenario.speed)
        object.__setattr__(self, "deck_point", hull_deck_point(self.vessel) if self.deck_point is None
                           else tuple(float(c) for c in self.deck_point))
        if self.rudder_limits is not None:
            if len(self.rudder_limits) != 2:
                raise ValueError(f"rudder_limits must be (max angle rad, max rate rad/s), got {self.rudder_limits}")
            angle = check_positive("rudder_limits[0]", self.rudder_limits[0], "rad")
            check_positive("rudder_limits[1]", self.rudder_limits[1], "rad/s")
            if angle >= math.pi / 2:
                raise ValueError(f"rudder_limits[0] = {angle} rad is not below pi/2: give the angle in rad")
        if self.model_servo not in (True, False, "auto"):
            raise ValueError(f"model_servo must be True, False or 'auto', got {self.model_servo!r}")
        if self.servo is not None and not (math.isfinite(self.servo) and self.servo >= 0):
            raise ValueError(f"servo must be a time constant >= 0 in s, got {self.servo}")
        check_disturbance(self.disturbance)
        if self.heading_limit is not None and not (0 < self.heading_limit <= math.pi / 2):
            raise ValueError(f"heading_limit must be in (0, pi/2] rad, got {self.heading_limit}")
        check_window("duration", self.duration, self.Ts)
        check_window("identification_time", self.identification, self.Ts, minimum=IDENTIFICATION_MIN)
        if self.comparator_plant not in ("hull", "thesis"):
            raise ValueError(f"comparator_plant must be 'hull' or 'thesis', got {self.comparator_plant!r}")
        if self.horizon is not None:
            check_horizon(self.horizon)
        if (self.change_to is None) != (self.change_at is None):
            raise ValueError("change_to and change_at go together: the sea the ship meets and when (s into the "
                             "evaluation window)")
        if self.change_to is not None:
            if not isinstance(self.change_to, Scenario):
                raise TypeError(f"change_to must be a Scenario, got {type(self.change_to).__name__}")
            if abs(self.change_to.speed - self.scenario.speed) > 1e-9:
                raise ValueError(f"a sea change keeps the ship's speed: change_to sails at {self.change_to.speed} "
                                 f"m/s, the scenario at {self.scenario.speed} m/s")
            if not (0 < self.change_at < self.duration) or abs(self.change_at / self.Ts - round(self.change_at
                                                                                                 / self.Ts)) > 1e-9:
                raise ValueError(f"change_at must be a whole multiple of Ts inside the evaluation window (0, "
                                 f"{self.duration:g}) s, got {self.change_at:g} s")
            if self.wave_input != "force":
                raise ValueError("a sea change is simulated with wave_input='force' only")
        if self.yaw_load not in (True, False, "auto"):
            raise ValueError(f"yaw_load must be True, False or 'auto', got {self.yaw_load!r}")
        if self.reidentify and self.disturbance != "load":
            raise ValueError("reidentify needs the load-disturbance model (disturbance='load')")
        if isinstance(self.command_delay, bool) or self.command_delay not in (0, 1):
            raise ValueError(f"command_delay must be 0 or 1 (periods), got {self.command_delay!r}")
        if self.command_delay and self.preview != "none":
            raise ValueError("a wave preview's leads count from the measurement: it does not run with "
                             "command_delay 1")
        self._check_preview()

    def _check_preview(self) -> None:
        if self.preview not in PREVIEW_KINDS:
            raise ValueError(f"preview must be one of {PREVIEW_KINDS}, got {self.preview!r}")
        if self.preview == "none":
            return
        if self.disturbance != "load":
            raise ValueError("a wave preview needs the load-disturbance model (disturbance='load')")
        if self.preview in ("surrogate", "radar") and self.change_to is not None:
            raise ValueError(f"the {self.preview} preview reads one sea realisation: it does not run with a sea "
                             "change (use preview='exact')")
        if not (math.isfinite(self.preview_correlation) and 0 < self.preview_correlation <= 1):
            raise ValueError(f"preview_correlation must be in (0, 1], got {self.preview_correlation}")
        lo, hi = self.preview_range
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi):
            raise ValueError(f"preview_range must be (nearest, farthest) range in m with 0 <= nearest < farthest, "
                             f"got {self.preview_range}")
        check_positive("preview_noise", self.preview_noise, "(fraction of the elevation SD)")
        check_positive("preview_window", self.preview_window, "s")

    @property
    def change_time(self) -> float | None:
        """Absolute time of the sea change (s), or None."""
        return None if self.change_at is None else self.identification + self.change_at


@dataclass
class RunMeasures:
    """Seakeeping measures of one controller on one realisation (SI units, radians)."""

    controller: str
    roll_rms: float
    roll_rms_open: float
    roll_var_reduction_pct: float
    mii_per_min: float
    mii_open_per_min: float
    mii_rice_per_min: float
    roll_acc_rms: float
    yaw_rms: float
    max_abs_heading_deviation: float
    rudder_rms: float
    max_abs_rudder: float
    max_abs_rudder_rate: float
    fraction_at_angle_limit: float
    fraction_at_rate_limit: float
    bound_violations: int
    fallbacks: int
    faults: int
    rro_5deg_pct: float
    roll_rms_after_change: float | None = None
    roll_rms_open_after_change: float | None = None
    reidentifications: int | None = None
    reidentification_time: float | None = None
    preview_correlation: dict | None = None

    @property
    def roll_rms_reduction_pct(self) -> float:
        return sk.reduction(self.roll_rms, self.roll_rms_open)

    @property
    def roll_rms_reduction_after_change_pct(self) -> float | None:
        """Roll RMS reduction over the last ``AFTER_CHANGE_WINDOW`` s of a sea-change run, else None."""
        if self.roll_rms_after_change is None:
            return None
        return sk.reduction(self.roll_rms_after_change, self.roll_rms_open_after_change)

    @property
    def mii_reduction_pct(self) -> float:
        return sk.reduction(self.mii_per_min, self.mii_open_per_min) if self.mii_open_per_min > 0 else float("nan")


@dataclass
class RealisationOutcome:
    """Results of all controllers on one realisation."""

    seed: int
    theta: np.ndarray
    identification_stable: bool
    measures: dict
    results: dict
    wall_time: dict


def comparator_plant(config: ExperimentConfig):
    """The rudder-to-roll TF the comparators are designed on (``config.comparator_plant``)."""
    if config.comparator_plant == "thesis":
        return thesis_rudder_to_roll()
    return rudder_to_roll(config.vessel, config.rudder, config.scenario.speed)


def _comparator_scale(config: ExperimentConfig) -> float:
    """The comparators' frequency scale: 1 on the thesis plant, the hull's roll frequency ratio on its own."""
    if config.comparator_plant == "thesis":
        return 1.0
    return hull_frequency_scale(config.vessel, config.rudder, config.scenario.speed)


def comparator_design_error(name: str, config: ExperimentConfig) -> str | None:
    """Why comparator ``name`` cannot be designed on ``config``'s hull at its speed (``make_comparator``), or None.

    The thesis designs (equations 5.29, 6.10, 6.19) need a rudder-to-roll plant without poles in the closed right
    half plane; a hull that is directionally unstable at the speed has one.
    """
    scale = _comparator_scale(config)
    try:
        thesis_design(name, comparator_plant(config), scale)
    except ValueError as exc:
        return str(exc)
    return None


def make_comparator(name: str, config: ExperimentConfig, autopilot: CourseAutopilot) -> DiscreteController:
    """Discrete comparator ``name`` with the thesis design parameters (equations 5.29, 6.10, 6.19), their frequencies
    carried over to the hull's roll (``hull_frequency_scale``)."""
    scale = _comparator_scale(config)
    try:
        C, w = thesis_design(name, comparator_plant(config), scale)
    except ValueError as exc:
        raise ValueError(f"the {name} comparator cannot be designed on the {config.vessel.name} at "
                         f"{config.scenario.speed:g} m/s: {exc}; sail without it (--controllers open,rhc)") from None
    check_on_plant(C, rudder_to_roll(config.vessel, config.rudder, config.scenario.speed), name)
    return DiscreteController(C, config.Ts, prewarp=w, autopilot=autopilot)


def augmented_model(config: ExperimentConfig, estimator) -> tuple[AugmentedModel, np.ndarray]:
    """``(model, Q)``: the augmented model (equation (15) of the slides, or its load form) on the identified disturbance
    filter and its filter's process noise; an unstable estimate is scaled to spectral radius 0.995."""
    v, r = config.vessel, config.rudder
    if isinstance(estimator, ShapingFilterEstimator):
        rho = estimator.spectral_radius
        scale = 0.995 / rho if rho >= 1.0 else 1.0
        model = AugmentedModel.for_ship(v, r, config.scenario.speed, estimator.A_w * scale, config.Ts)
        return model, linalg.block_diag(np.diag(config.ship_process_noise), estimator.process_noise_covariance())
    Ad, start = estimator.A_d, 0
    for q in estimator.orders:  # scales every AR pole of each load's companion block by its own factor
        block = Ad[start:start + q, start:start + q]
        rho_q = float(np.max(np.abs(np.linalg.eigvals(block))))
        if rho_q >= 1.0:
            block[0] *= (0.995 / rho_q) ** np.arange(1, q + 1)
        start += q
    # The hull the filter was identified through (``fit_load_estimator``: with the servo if the model has one).
    model = AugmentedModel.build_load(estimator.Ac, estimator.Bc, estimator.Ec, Ad, config.Ts, estimator.orders,
                                      load_columns(v, r, config.scenario.speed, config.Ts,
                                                   config.model_servo_time_constant))
    return model, estimator.augmented_process_noise()


def fit_load_estimator(config: ExperimentConfig, record: SimulationResult, order, yaw: bool) -> LoadFilterEstimator:
    """The load filter (with the wave yaw moment if ``yaw``) identified on an open-loop ``record``."""
    Ac, Bc, Ec = ship_load_model(config.vessel, config.rudder, config.scenario.speed, config.Ts, yaw,
                                 servo=config.model_servo_time_constant)
    est = LoadFilterEstimator(Ac, Bc, Ec, Sensors(config.sensor_noise).covariance, order=order)
    return est.fit(record.y, record.command)


def choose_load_model(config: ExperimentConfig, both: LoadFilterEstimator, roll: LoadFilterEstimator,
                      record: SimulationResult) -> tuple[LoadFilterEstimator, dict]:
    """``yaw_load="auto"``: ``both`` (roll and yaw loads) if its roll forecasts of ``record``, 1-12 samples
    ahead through its own filter, have at most ``YAW_TOLERANCE`` times the mean square error of ``roll``'s, else
    ``roll``; with the mean square errors of both (``{"roll+yaw": .., "roll": ..}``)."""
    scores = {}
    for name, est in (("roll+yaw", both), ("roll", roll)):
        model, Q = augmented_model(replace(config, disturbance="load"), est)
        kf = AugmentedKalmanFilter(model.A, model.B, model.C, Q, Sensors(config.sensor_noise).covariance,
                                   limits=MEASUREMENT_LIMITS, initial_state=model.initial_state)
        scores[name] = roll_forecast_error(kf, model.A, model.B, model.C, record.y, record.command,
                                           YAW_SELECTION_STEPS)
    return (both if scores["roll+yaw"] <= YAW_TOLERANCE * scores["roll"] else roll), scores


def make_rhc(config: ExperimentConfig, estimator, sensors_cov: np.ndarray) -> RHCController:
    """The RHC of equation (16) of the slides on the augmented model with the identified disturbance filter.

    ``estimator`` is a fitted ``ShapingFilterEstimator`` (``config.disturbance == "slides"``) or
    ``LoadFilterEstimator`` (``"load"``, with the yaw load if it fitted one). An unstable estimate is scaled
    to spectral radius 0.995 (the outcome records ``identification_stable = False``): the controller must get
    a stable model.
    """
    model, Q = augmented_model(config, estimator)
    return RHCController(model, Q, sensors_cov, config.rhc_weights, config.rhc_horizon, config.u_max, config.rate,
                         solver=config.solver, heading_limit=config.heading_limit,
                         heading_constraint=config.heading_constraint, heading_margin=config.heading_margin,
                         iteration_budget=config.iteration_budget, command_delay=config.command_delay)


def measure(res: SimulationResult, open_res: SimulationResult, name: str, config: ExperimentConfig,
            u_prev: float) -> RunMeasures:
    """Seakeeping measures of ``res`` against the open-loop reference ``open_res``."""
    ratio = sk.tipping_ratio(res.state, res.accel, config.deck_point)
    ratio_open = sk.tipping_ratio(open_res.state, open_res.accel, config.deck_point)
    lat, _ = sk.lateral_force_estimator(res.state, res.accel, config.deck_point)
    roll, roll_open = sk.rms(res.roll), sk.rms(open_res.roll)
    return RunMeasures(
        controller=name,
        roll_rms=roll,
        roll_rms_open=roll_open,
        roll_var_reduction_pct=sk.reduction(roll**2, roll_open**2),
        mii_per_min=sk.mii_per_minute(ratio, res.t),
        mii_open_per_min=sk.mii_per_minute(ratio_open, open_res.t),
        mii_rice_per_min=sk.rice_mii_per_minute(lat, res.t),
        roll_acc_rms=sk.rms(res.roll_acceleration),
        yaw_rms=sk.rms(res.yaw),
        max_abs_heading_deviation=float(np.max(np.abs(res.yaw))),
        rudder_rms=sk.rms(res.delta),
        max_abs_rudder=float(np.max(np.abs(res.delta))),
        max_abs_rudder_rate=float(np.max(np.abs(res.delta_rate))),
        fraction_at_angle_limit=sk.fraction_at_limit(res.delta, config.u_max),
        fraction_at_rate_limit=sk.fraction_at_limit(res.delta_rate, config.rate, tol=1e-3),
        bound_violations=sk.bound_violations(res.command, config.u_max, config.rate * config.Ts, u_prev),
        fallbacks=res.fallbacks,
        faults=int(sum(res.faults.values())),
        rro_5deg_pct=sk.rro(5 * DEG, roll**2, roll_open**2),
        preview_correlation=res.meta.get("preview_correlation"),
        **_change_measures(res, open_res, config),
    )


def _change_measures(res: SimulationResult, open_res: SimulationResult, config: ExperimentConfig) -> dict:
    """The sea-change figures of a run: roll over the last window and the switches of a re-identifying RHC."""
    out: dict = {}
    if config.change_at is not None:
        end = config.identification + config.duration
        start = max(config.change_time, end - AFTER_CHANGE_WINDOW)
        after, after_open = res.t >= start - 1e-9, open_res.t >= start - 1e-9
        out["roll_rms_after_change"] = sk.rms(res.roll[after])
        out["roll_rms_open_after_change"] = sk.rms(open_res.roll[after_open])
    switches = res.meta.get("switch_times")
    if switches is not None:
        out["reidentifications"] = len(switches)
        late = [t - config.change_at for t in switches if config.change_at is not None and t >= config.change_at]
        out["reidentification_time"] = late[0] if late else None
    return out


class Realisation:
    """One realisation after the identification phase, ready to evaluate any number of controllers.

    Construction runs steps 1 (identification) of the module docstring; ``evaluate`` runs step 3 for one
    controller, always from the same state and with the same sensor-noise sequence.
    """

    def __init__(self, config: ExperimentConfig, seed: int) -> None:
        self.config, self.seed = config, int(seed)
        (waves_seed, ident_noise_seed, eval_noise_seed, after_seed,
         self._preview_seed) = np.random.SeedSequence(self.seed).spawn(5)
        sc = config.scenario
        realisation = WaveRealisation.sample(sc.sea, sc.speed, np.random.default_rng(waves_seed),
                                             config.n_components)
        loads = WaveLoads.for_vessel(config.vessel, config.rudder, realisation)
        self.loads_after: WaveLoads | None = None
        if config.change_to is not None:
            after = config.change_to
            self.loads_after = WaveLoads.for_vessel(config.vessel, config.rudder, WaveRealisation.sample(
                after.sea, after.speed, np.random.default_rng(after_seed), config.n_components))
            # Before the change (the identification included) the loads are the first sea's.
            loads = SeaChange(loads, self.loads_after, config.change_time)
        self.sim = ShipSimulator(config.vessel, config.rudder, sc.speed, loads, config.wave_input, config.dt,
                                 config.machinery)
        self._ident_noise_seed = ident_noise_seed
        self.autopilot = CourseAutopilot.design(config.vessel, config.rudder, sc.speed)
        sensors = Sensors(config.sensor_noise, np.random.default_rng(ident_noise_seed))
        self.ident, self.x_id, self.d_id = self.sim.run(self.autopilot, config.identification, 0.0, None, 0.0,
                                                        sensors, config.Ts)
        self._shaping_estimator: ShapingFilterEstimator | None = None
        self._load_estimators: dict[tuple, LoadFilterEstimator] = {}
        self.load_model_scores: dict[str, float] = {}
        self._eval_state = np.random.default_rng(eval_noise_seed).bit_generator.state
        self.results: dict[str, SimulationResult] = {}
        self.wall_time: dict[str, float] = {}

    @property
    def shaping_estimator(self) -> ShapingFilterEstimator:
        """The slides' shaping filter (eq. (5)) identified on the open-loop roll record (on first use)."""
        if self._shaping_estimator is None:
            est = ShapingFilterEstimator(Ts=self.config.Ts)
            i_p, i_phi = MEASUREMENTS.index("p"), MEASUREMENTS.index("phi")
            for y in self.ident.y:
                est.update(p=y[i_p], phi=y[i_phi])
            self._shaping_estimator = est
        return self._shaping_estimator

    def load_estimator(self, order: int | None = None, yaw: bool | str | None = None) -> LoadFilterEstimator:
        """The load filter identified on this realisation's open-loop record (fitted once per order and model).

        ``yaw`` (default ``config.yaw_load``): with the wave yaw moment (True), without (False), or whichever
        of the two ``"auto"`` picks (``choose_load_model``: the yaw model if it forecasts the record's roll 1-12
        samples ahead with at most ``YAW_TOLERANCE`` times the roll-only model's mean square error;
        ``load_model_scores`` keeps both).
        """
        cfg = self.config
        order = order or cfg.load_order
        yaw = cfg.yaw_load if yaw is None else yaw
        key = (order, yaw if yaw == "auto" else bool(yaw))
        if key not in self._load_estimators:
            if yaw == "auto":
                est, self.load_model_scores = choose_load_model(cfg, self.load_estimator(order, True),
                                                                self.load_estimator(order, False), self.ident)
            else:
                est = fit_load_estimator(cfg, self.ident, order, bool(yaw))
            self._load_estimators[key] = est
        return self._load_estimators[key]

    def estimator(self, disturbance: str | None = None):
        """The identified disturbance filter of ``disturbance`` (default the config's)."""
        if check_disturbance(disturbance or self.config.disturbance) == "slides":
            return self.shaping_estimator
        return self.load_estimator()

    def controller(self, name: str, horizon: int | None = None, disturbance: str | None = None):
        """A fresh controller ``name`` (one of ``CONTROLLERS``) for this realisation."""
        config = self.config if horizon is None else replace(self.config, horizon=int(horizon))
        if disturbance is not None:
            config = replace(config, disturbance=disturbance)
        if name == "open":
            return self.autopilot
        if name == "rhc":
            ctrl = make_rhc(config, self.estimator(config.disturbance), Sensors(config.sensor_noise).covariance)
            if config.disturbance == "slides":
                # As on the slides: the roll at hand-over is attributed to the waves, the heading to the ship.
                ctrl.reset(ctrl.model.initial_state(self.ident.y[-1]))
                ctrl.u_prev = self.hand_over_command
            else:
                self._hand_over(ctrl)
            sensor = make_preview_sensor(config, self.sim.loads, np.random.default_rng(self._preview_seed))
            if sensor is not None:
                ctrl.calibrate_preview(self.ident.y, self.ident.command, self.estimator(config.disturbance).loads)
            if config.reidentify:
                ctrl = ReidentifyingRHC(ctrl, self.estimator(config.disturbance))
            return ctrl if sensor is None else PreviewFeed(ctrl, sensor, config.identification, config.Ts)
        return make_comparator(name, config, self.autopilot)

    def estimator_after_change(self) -> LoadFilterEstimator:
        """The load filter identified in the open loop on the sea after the change (the reference controller
        of a sea-change study: identified on that sea from the start). The ship sails the second sea alone for
        ``identification_time`` with the autopilot, with this realisation's identification sensor noise."""
        cfg = self.config
        if self.loads_after is None:
            raise ValueError("this realisation has no sea change (config.change_to is None)")
        sim = replace(self.sim, loads=self.loads_after)
        sensors = Sensors(cfg.sensor_noise, np.random.default_rng(self._ident_noise_seed))
        ident, _, _ = sim.run(self.autopilot, cfg.identification, 0.0, None, 0.0, sensors, cfg.Ts)
        if cfg.yaw_load == "auto":
            both, roll = (fit_load_estimator(cfg, ident, cfg.load_order, yaw) for yaw in (True, False))
            return choose_load_model(cfg, both, roll, ident)[0]
        return fit_load_estimator(cfg, ident, cfg.load_order, bool(cfg.yaw_load))

    def controller_identified_after_change(self) -> RHCController:
        """The RHC designed on ``estimator_after_change`` and handed over like ``controller("rhc")`` (its filter
        run over the end of this realisation's identification record)."""
        cfg = self.config
        ctrl = make_rhc(replace(cfg, disturbance="load"), self.estimator_after_change(),
                        Sensors(cfg.sensor_noise).covariance)
        self._hand_over(ctrl)
        return ctrl

    @property
    def hand_over_command(self) -> float:
        """The last open-loop command as the machinery took it (clipped to the rudder's range, rad): where the
        rate bound of every controller handed over starts."""
        return float(np.clip(self.ident.command[-1], -self.config.u_max, self.config.u_max))

    def _hand_over(self, ctrl: RHCController) -> None:
        """Start a load-model RHC where the open loop ends: its filter run over the last ``warm_up`` s of the
        identification record, the previous command the autopilot's last (clipped to the rudder's range)."""
        cfg = self.config
        n = int(round(cfg.warm_up / cfg.Ts))
        ctrl.warm_start(self.ident.y[-n:], self.ident.command[-n:])

    def evaluate(self, name: str, horizon: int | None = None, label: str | None = None,
                 disturbance: str | None = None) -> SimulationResult:
        """Run controller ``name`` over the evaluation window; stored under ``label`` (default ``name``)."""
        if name not in CONTROLLERS:
            raise ValueError(f"unknown controller {name!r}; choose from {CONTROLLERS}")
        config = self.config
        meta = {"controller": name, "horizon": int(horizon or config.rhc_horizon),
                "disturbance": disturbance or config.disturbance}
        return self.run_controller(self.controller(name, horizon, disturbance), label or name, meta)

    def run_controller(self, ctrl, label: str, meta: dict | None = None, observer=None,
                       sensor_faults: dict | None = None) -> SimulationResult:
        """Run any controller over the evaluation window (same state and sensor noise as every other run).

        ``meta["controller"]`` names the kind of controller for the measures; ``observer`` is passed to
        ``ShipSimulator.run`` (true-state experiments); ``sensor_faults`` (sample index -> kind) injects
        ``plant.sensors.motion.FaultySensors`` faults into the same noisy measurements. With
        ``config.command_delay`` 1 every controller but the open loop's autopilot (the ship as it sails without
        the stabiliser, as while identifying) runs one period late (``OnePeriodLate``).
        """
        config = self.config
        noise = np.random.default_rng()
        noise.bit_generator.state = self._eval_state
        sensors = (Sensors(config.sensor_noise, noise) if sensor_faults is None
                   else FaultySensors(sensor_faults, config.sensor_noise, noise))
        loop = ctrl
        if config.command_delay and ctrl is not self.autopilot:
            loop = OnePeriodLate(ctrl, self.hand_over_command)
        t0 = time.perf_counter()
        res, _, _ = self.sim.run(loop, config.duration, config.identification, self.x_id, self.d_id,
                                 sensors, config.Ts, observer)
        self.wall_time[label] = time.perf_counter() - t0
        worst = float(np.max(np.abs(res.roll))) if res.roll.size else 0.0
        if not worst <= DIVERGED_ROLL:
            raise ValueError(f"the simulation of {label!r} on the {config.vessel.name} diverged: roll reached "
                             f"{np.degrees(worst):.3g} deg (beyond {np.degrees(DIVERGED_ROLL):g} deg a linear hull "
                             "model means nothing); check the hull's stability and the controller")
        res.meta = {"scenario": config.scenario.name, "controller": label, "seed": self.seed, **(meta or {})}
        if isinstance(ctrl, PreviewFeed):
            res.meta["preview_correlation"] = ctrl.correlation(self.sim.loads, config.vessel.restoring)
            ctrl = ctrl.controller
        if isinstance(ctrl, ReidentifyingRHC):
            res.meta["switch_times"] = list(ctrl.switch_times)
        self.results[label] = res
        return res

    def measures(self, label: str) -> RunMeasures:
        """Measures of the stored run ``label`` against the open-loop reference (evaluated on demand)."""
        if "open" not in self.results:
            self.evaluate("open")
        name = self.results[label].meta["controller"]
        # The rate bound counts from the last open-loop command as the machinery took it (within +-u_max),
        # which is what the controllers are handed (``controller``).
        u_prev = self.hand_over_command
        return measure(self.results[label], self.results["open"], name, self.config, u_prev)


def run_realisation(config: ExperimentConfig, seed: int, controllers=CONTROLLERS) -> RealisationOutcome:
    """Identification, design and evaluation of ``controllers`` on realisation ``seed``."""
    unknown = set(controllers) - set(CONTROLLERS)
    if unknown:
        raise ValueError(f"unknown controllers {sorted(unknown)}; choose from {CONTROLLERS}")
    real = Realisation(config, seed)
    real.evaluate("open")
    for name in controllers:
        if name != "open":
            real.evaluate(name)
    measures = {name: real.measures(name) for name in real.results}
    est = real.estimator()
    return RealisationOutcome(real.seed, est.theta, est.is_stable, measures, real.results, real.wall_time)


def cheap_control_bound(config: ExperimentConfig) -> float:
    """Lower bound on the roll-variance ratio for the scenario (equation 5.8 of the thesis), from a fit of its 3.13.

    The scenario's encounter-domain roll spectrum (linear hull) is fitted with the thesis filter H(s); the
    returned ratio ``2 q |H(q)|^2 / var`` uses our hull's RHP zero ``q``. The best achievable roll RMS
    reduction by any linear controller with unlimited rudder is then ``100 (1 - sqrt(ratio))``.
    """
    sc = config.scenario
    w, s = encounter_roll_spectrum(config.vessel, config.rudder, sc.speed, sc.sea, np.linspace(0.02, 3.0, 600))
    w0, lam, _ = sk.fit_shaping_filter(w, s)
    zeros = rudder_to_roll(config.vessel, config.rudder, sc.speed).zeros()
    q = float(np.max(zeros.real))
    return sk.cheap_control_variance_ratio(q, w0, lam)
