"""The options and parsers the ``rrs`` subcommands share, and the study configuration they build.

The option types (each raises ``argparse.ArgumentTypeError``, which argparse reports as one line naming the
option), the option groups several subcommands take (``add_common``, ``add_preview``, ``add_disturbance``,
``add_sea``), the hull and sea a command sails (``_base_config``, ``_sailing``, ``_check_hull``) and the
``config`` block of every JSON output (``_config_block``). The command itself is ``rhc.studies.cli``.

Sources: [Macovez2008], [DeDona2004], [SonNomoto1981], [Hasselmann1973].
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import textwrap
from dataclasses import replace
from importlib import metadata

from estimation.load_filter import MAX_ORDER
from plant.hulls.interface import BUILT_IN, deck_point, describe_error, load_vessel, user_frame
from plant.hulls.linearize import roll_mode
from plant.scenarios import SCENARIOS, default_scenario, scenario
from plant.sensors.preview import PREVIEW_KINDS
from plant.sensors.preview_sensors import ASSIMILATION_WINDOW
from plant.sensors.wave_radar import NOISE as RADAR_NOISE
from plant.sensors.wave_radar import RANGE as RADAR_RANGE
from plant.units import DEG, KNOT, knots_to_ms
from rhc.model import DISTURBANCE_MODELS
from rhc.qp import MAX_HORIZON
from rhc.studies.engine import Engine, check_scheduler
from rhc.studies.experiment import IDENTIFICATION_MIN, WINDOW_MAX, ExperimentConfig

SCENARIO_HELP = ("scenarios (15 kn): A beam seas 90 deg, Hs 2.5 m, T1 7.5 s; B quartering 45 deg, Hs 2.5 m, T1 7.5 s; "
                 "C bow 135 deg, Hs 4 m, T1 9.5 s; M moderate: as A with Hs 1.5 m")


CONTROLLER_HELP = ("controllers: open (course autopilot only), rhc (receding-horizon control), cheap (minimum-variance "
                   "cheap control, thesis 5.29), notch (single notch 6.10), double-notch (6.19)")


def version() -> str:
    try:
        return metadata.version("rudder-rhc")
    except metadata.PackageNotFoundError:
        return "unknown (not installed)"


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        # An abbreviation that means one option today means another, or is refused as ambiguous, once an option
        # with the same prefix is added (--rudder: --rudder-limits, and later --rudder-area): options by full name.
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line, exit status 2
        sys.stderr.write(f"rrs: error: {message}\n")
        raise SystemExit(2)


class _Formatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """``(default: X)`` after each option's help, unless the help says its default itself or there is none
    (an option whose absence means something states what in its help). A list default is shown as the comma
    list one would type."""

    def _get_help_string(self, action):
        if action.default is None or "default" in (action.help or ""):
            return action.help
        if isinstance(action.default, list | tuple):
            typed = ",".join(str(v) for v in action.default).replace("%", "%%")
            return f"{action.help} (default: {typed})"
        return super()._get_help_string(action)



# Option types: each raises argparse.ArgumentTypeError, which argparse reports as one line naming the option.
def _int_at_least(least: int, most: int | None = None):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if value < least or (most is not None and value > most):
            bound = f"in {least}..{most}" if most is not None else f">= {least}"
            raise argparse.ArgumentTypeError(f"must be {bound}, got {value}")
        return value
    return parse



def _window(least: float):
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
        if not (math.isfinite(value) and least <= value <= WINDOW_MAX):
            raise argparse.ArgumentTypeError(f"must be between {least:g} and {WINDOW_MAX:g} s, got {text}")
        if abs(value / 0.25 - round(value / 0.25)) > 1e-9:
            raise argparse.ArgumentTypeError(f"must be a whole multiple of 0.25 s, got {text}")
        return value
    return parse



def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None



def _fraction(text: str) -> float:
    value = _number(text)
    if not 0 < value <= 1:
        raise argparse.ArgumentTypeError(f"must be in (0, 1], got {text!r}")
    return value



def _range_pair(text: str) -> tuple[float, float]:
    parts = text.split(",")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"must be NEAR,FAR in m, got {text!r}")
    near, far = (_number(p) for p in parts)
    if not 0 <= near < far:
        raise argparse.ArgumentTypeError(f"needs 0 <= NEAR < FAR (m), got {text!r}")
    return near, far



def _positive(text: str) -> float:
    value = _number(text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be positive, got {text}")
    return value



def _non_negative(text: str) -> float:
    value = _number(text)
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text}")
    return value



def _heading_limit(text: str) -> float:
    """``--heading-limit`` in deg, in [1, 90]: below a degree (heading sensors' noise is a tenth of one) it is
    radians given by mistake."""
    value = _positive(text)
    if value > 90:
        raise argparse.ArgumentTypeError(f"must be at most 90 deg, got {text}")
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text}: a heading limit below 1 deg looks like radians; give degrees "
                                         f"({text} rad would be {value / DEG:.3g} deg)")
    return value



def _choices_list(allowed, upper: bool = False):
    def parse(text: str) -> list[str]:
        items = [x.strip().upper() if upper else x.strip() for x in text.split(",") if x.strip()]
        if not items:
            raise argparse.ArgumentTypeError("empty list")
        bad = [x for x in items if x not in allowed]
        if bad:
            raise argparse.ArgumentTypeError(f"unknown {', '.join(bad)}; choose from {', '.join(allowed)}")
        return list(dict.fromkeys(items))
    return parse



def _scheduler(text: str) -> str:
    try:
        return check_scheduler(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("scheduler ")) from None



def _floats(text: str) -> list[float]:
    items = [x.strip() for x in text.split(",") if x.strip()]
    try:
        values = [float(x) for x in items]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a comma list of numbers, got {text!r}") from None
    if not values or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected a comma list of finite numbers, got {text!r}")
    return values



def _headings(text: str) -> list[float]:
    """``START:STOP:STEP`` (inclusive, degrees) or a comma list."""
    if ":" not in text:
        return sorted(set(_floats(text)))
    try:
        start, stop, step = (float(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected START:STOP:STEP in degrees, got {text!r}") from None
    if not (step > 0 and stop >= start and math.isfinite(start + stop + step)) or (stop - start) / step > 360:
        raise argparse.ArgumentTypeError(f"expected START <= STOP and 0 < STEP (at most 360 headings), got {text!r}")
    return [start + k * step for k in range(int(math.floor((stop - start) / step + 1e-9)) + 1)]



def _engine(args) -> Engine:
    """The engine of ``--scheduler`` and ``--workers`` (one local worker means: in this process)."""
    scheduler = "none" if args.workers == 1 and args.scheduler == "local" else args.scheduler
    return Engine(scheduler, args.workers)



def _horizons(text: str) -> list[int]:
    parse = _int_at_least(1, MAX_HORIZON)
    items = [x.strip() for x in text.split(",") if x.strip()]
    if not items:
        raise argparse.ArgumentTypeError("empty list")
    try:
        return sorted(set(parse(x) for x in items))
    except argparse.ArgumentTypeError as exc:
        raise argparse.ArgumentTypeError(f"each horizon {exc}") from None



def _prepare_outputs(args) -> None:
    """Create (or refuse) every output folder and check every output file before any computation."""
    for option, folder in (("--out", args.out), ("--timeseries", getattr(args, "timeseries", None))):
        if folder is None:
            continue
        if os.path.exists(folder) and not os.path.isdir(folder):
            raise ValueError(f"{option} {folder!r} exists and is not a folder")
        try:
            os.makedirs(folder, exist_ok=True)
            probe = os.path.join(folder, ".rrs-write-test")
            with open(probe, "w"):
                pass
            os.remove(probe)
        except OSError as exc:
            raise ValueError(f"{option} {folder!r} cannot be written: {exc.strerror or exc}") from None
    if args.json:
        if os.path.isdir(args.json):
            raise ValueError(f"--json {args.json!r} is a folder; give a file name")
        parent = os.path.dirname(os.path.abspath(args.json))
        existed = os.path.exists(args.json)
        try:
            os.makedirs(parent, exist_ok=True)
            with open(args.json, "a"):
                pass
            if not existed:
                os.remove(args.json)
        except OSError as exc:
            raise ValueError(f"--json {args.json!r} cannot be written: {exc.strerror or exc}") from None



def _vessel(text: str) -> str:
    """``--vessel``: a built-in hull's name or ``module:Class`` (imported and checked when the run starts)."""
    if text in BUILT_IN or (":" in text and all(text.split(":", 1))):
        return text
    raise argparse.ArgumentTypeError(f"{text!r}: choose one of {', '.join(BUILT_IN)} or give module:Class or "
                                     f"path/to/file.py:Class")



def _rudder_limits(text: str) -> tuple[float, float]:
    """``--rudder-limits DEG,DEG_PER_S``: two positive numbers, the angle below 90 deg."""
    parts = text.split(",")
    try:
        angle, rate = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give two numbers, DEG,DEG_PER_S (e.g. 20,20)") from None
    if not (0 < angle < 90 and math.isfinite(rate) and rate > 0):
        raise argparse.ArgumentTypeError(f"{text!r}: the angle must be in (0, 90) deg and the rate positive")
    # No steering machinery holds less than a degree or turns slower than a degree a second: such numbers
    # are radians (0.6,0.2 would be 34.4 deg, 11.5 deg/s).
    if angle < 1 or rate < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: an angle below 1 deg or a rate below 1 deg/s looks like radians; "
                                         f"give degrees, DEG,DEG_PER_S ({text} rad would be "
                                         f"{angle / DEG:.3g},{rate / DEG:.3g})")
    return angle, rate



def _load_order(text: str):
    """``--load-order``: ``auto`` or a whole number in ``1..MAX_ORDER``."""
    if text == "auto":
        return text
    try:
        q = int(text)
    except ValueError:
        q = 0
    if not 1 <= q <= MAX_ORDER:
        raise argparse.ArgumentTypeError(f"{text!r}: give auto or a whole number in 1..{MAX_ORDER}")
    return q



def _base_config(args) -> ExperimentConfig:
    vessel, rudder = load_vessel(args.vessel)
    limits = None if args.rudder_limits is None else (args.rudder_limits[0] * DEG, args.rudder_limits[1] * DEG)
    mach = vessel.machinery()
    # In degrees, as given: the machinery's own limits are met exactly by the numbers it prints.
    own_deg = (mach["max_angle"] / DEG, mach["max_rate"] / DEG)
    given_deg = args.rudder_limits
    if given_deg is not None and any(g > o * (1 + 1e-12) for g, o in zip(given_deg, own_deg, strict=True)):
        own = f"{own_deg[0]:.4g},{own_deg[1]:.4g}"
        raise ValueError(f"--rudder-limits {args.rudder_limits[0]:g},{args.rudder_limits[1]:g}: beyond the "
                         f"{vessel.name} steering machinery's own {own} (deg, deg/s); give at most {own}")
    sc = scenario(_scenario_names(args)[0])
    given, option = getattr(args, "speed", None), "--speed"
    if given is None and getattr(args, "speeds", None):  # operability: its first speed
        given, option = args.speeds[0], "--speeds"
    if given is not None:  # the config is built at the speed sailed, inside the hull's range
        sc = replace(sc, speed=knots_to_ms(given))
    lo, hi = vessel.speed_range
    if not lo <= sc.speed <= hi:
        where = f"the {vessel.name} model's speed range {lo / KNOT:.3g}-{hi / KNOT:.3g} kn ({lo:g}-{hi:g} m/s)"
        if given is not None:
            raise ValueError(f"{option} {given:g} kn lies outside {where}")
        raise ValueError(f"scenario {sc.name} sails at {sc.speed / KNOT:.3g} kn, outside {where}: give --speed "
                         "within it")
    # The checks come first: the config derives its settings from the hull's linearisation.
    _check_hull(args, vessel, rudder, [sc.speed])
    cfg = ExperimentConfig(scenario=sc, vessel=vessel, rudder=rudder,
                           duration=args.duration, identification_time=args.identification,
                           disturbance=args.disturbance[0], rudder_limits=limits, load_order=args.load_order)
    if args.wave_input:
        cfg = replace(cfg, wave_input=args.wave_input)
    if getattr(args, "no_yaw_load", False):
        cfg = replace(cfg, yaw_load=False)
    if getattr(args, "command_delay", 0):
        cfg = replace(cfg, command_delay=args.command_delay)
    if getattr(args, "heading_limit", None) is not None:
        cfg = replace(cfg, heading_limit=args.heading_limit * DEG, heading_constraint=args.heading_constraint,
                      heading_margin=args.heading_margin)
    change_to, change_at = getattr(args, "change_to", None), getattr(args, "change_at", None)
    if (change_to is None) != (change_at is None):
        raise ValueError("--change-to and --change-at go together (the new sea, and when in the evaluation window)")
    if change_to is not None:
        if not change_at < args.duration:
            raise ValueError(f"--change-at {change_at:g} must be inside the evaluation window (--duration "
                             f"{args.duration:g} s)")
        # The sea changes; the ship keeps the run's speed (a named scenario's own speed may differ: S1, S2).
        cfg = replace(cfg, change_to=replace(scenario(change_to), speed=cfg.scenario.speed), change_at=change_at,
                      reidentify=not args.no_reidentify)
    elif getattr(args, "no_reidentify", False):
        raise ValueError("--no-reidentify needs a sea change (--change-to, --change-at)")
    if getattr(args, "preview", "none") != "none":
        cfg = replace(cfg, preview=args.preview, preview_correlation=args.preview_correlation,
                      preview_range=tuple(args.preview_range), preview_noise=args.preview_noise,
                      preview_window=args.preview_window)
    if getattr(args, "horizon", 0) is None:
        args.horizon_given = False
        args.horizon = cfg.rhc_horizon  # --horizon's default follows the hull (rhc.settings)
    return cfg



def _sailed(args, base: ExperimentConfig, sc) -> ExperimentConfig:
    """``base`` on the sea and speed it sails (``sc``: a scenario name or ``Scenario``), its horizon as given or,
    if ``--horizon`` was not, derived at that speed (which ``args.horizon`` then takes)."""
    cfg = replace(base, scenario=scenario(sc) if isinstance(sc, str) else sc)
    if getattr(args, "horizon_given", True):
        return replace(cfg, horizon=args.horizon)
    args.horizon = cfg.rhc_horizon
    return cfg



def _check_hull(args, vessel, rudder, speeds) -> None:
    """``check_vessel`` on the hull at each speed (m/s) of the command before any work, unless ``--no-check``."""
    if args.no_check:
        return
    from plant.hulls.checks import check_vessel

    if getattr(args, "rudder_area", None) is not None:  # the rudder sailed (rhc.studies.runner)
        rudder = replace(rudder, area=float(args.rudder_area))
    for speed in sorted(set(speeds)):
        try:
            check_vessel(vessel, rudder, speed)
        except Exception as exc:  # noqa: BLE001 - a user's hull: its own errors are reported in one line
            if not isinstance(exc, ValueError) and user_frame(exc.__traceback__) is None:
                raise
            raise ValueError(f"--vessel {args.vessel} fails the loading checks at {speed / KNOT:.3g} kn: "
                             f"{describe_error(exc) if user_frame(exc.__traceback__) else exc}; fix the hull, or "
                             f"sail it anyway with --no-check") from None



def _config_block(args, base: ExperimentConfig, argv: list[str], **extra) -> dict:
    """What was run: the ``config`` block of every JSON output."""
    return {"package_version": version(), "command_line": ["rrs", *argv], "subcommand": args.command,
            "vessel": args.vessel, "vessel_parameters": vessel_parameters(base.vessel, base.rudder,
                                                                        base.scenario.speed),
            "servo_s": base.servo_time_constant, "servo_in_model": base.model_servo_time_constant > 0,
            "seed": args.seed, "realisations": args.realisations, "duration_s": base.duration,
            "identification_s": base.identification, "wave_input": base.wave_input,
            "disturbance_models": list(args.disturbance), "rudder_area_m2": args.rudder_area or base.rudder.area,
            "u_max_deg": base.u_max / DEG, "rate_deg_s": base.rate / DEG, "Ts_s": base.Ts,
            "bound": bool(getattr(args, "bound", False)),
            "heading_limit_deg": None if base.heading_limit is None else float(f"{base.heading_limit / DEG:.10g}"),
            "heading_constraint": None if base.heading_limit is None else base.heading_constraint,
            "heading_margin": None if base.heading_limit is None else base.heading_margin,
            "yaw_load": base.yaw_load if base.disturbance == "load" else False,
            "change_to": None if base.change_to is None else base.change_to.name,
            "change_at_s": base.change_at, "reidentify": base.reidentify, "no_check": args.no_check,
            "command_delay": base.command_delay,
            "derived": base.derived_settings(), **_preview_block(base), **extra}



def derived_line(cfg: ExperimentConfig) -> str:
    """The lines under a table that say what followed the hull and by which rule (``rhc.settings``)."""
    d = cfg.derived_settings()

    def why(key: str) -> str:
        return "given" if d[key]["given"] else d[key]["rule"]

    N = d["horizon"]["value"]
    text = (f"Settings from the hull's roll period ({d['roll_period_s']['value']:.2f} s at "
            f"{cfg.scenario.speed / KNOT:.3g} kn): horizon N = {N} ({N * cfg.Ts:g} s; {why('horizon')}); load "
            f"model AR({d['load_order']['value']}) per load ({why('load_order')}); identification "
            f"{d['identification_s']['value']:g} s ({why('identification_s')}); filter warm-up "
            f"{d['warm_up_s']['value']:g} s ({why('warm_up_s')}); weights "
            + ", ".join(f"{k} {v:.3g}" for k, v in d["weights"]["value"].items())
            + f" ({why('weights')}); servo state in the model: {'yes' if d['servo_in_model']['value'] else 'no'} "
              f"({why('servo_in_model')})")
    return "\n".join(textwrap.wrap(text, 100))



def _preview_block(base: ExperimentConfig) -> dict:
    """The wave preview of a run, as its ``config`` block records it."""
    kind = base.preview
    return {"preview": kind,
            "preview_correlation": base.preview_correlation if kind == "surrogate" else None,
            "preview_range_m": list(base.preview_range) if kind == "radar" else None,
            "preview_noise": base.preview_noise if kind == "radar" else None,
            "preview_window_s": base.preview_window if kind in ("surrogate", "radar") else None}



def vessel_parameters(vessel, rudder, speed: float) -> dict:
    """A hull's facts as ``rrs vessels`` lists them (SI, degrees at the edge): dimensions, GM, roll period and
    damping at ``speed``, rudder area, limits and servo, speed range, the deck point of the MII, the rudder's own
    numbers, source."""
    mach = vessel.machinery()
    wn, zeta = roll_mode(vessel, rudder, speed)
    return {"name": vessel.name, "length_m": vessel.length, "beam_m": vessel.beam, "draught_m": vessel.draught,
            "displacement_m3": vessel.displacement, "GM_m": vessel.GM, "roll_period_s": 2 * math.pi / wn,
            "roll_damping": zeta, "at_speed_m_s": speed, "rudder_area_m2": getattr(rudder, "area", None),
            "max_rudder_deg": mach["max_angle"] / DEG, "max_rudder_rate_deg_s": mach["max_rate"] / DEG,
            "servo_s": mach["time_constant"], "speed_range_m_s": list(vessel.speed_range),
            "deck_point_m": list(deck_point(vessel)), "rudder": _rudder_fields(rudder), "source": vessel.source}


def _rudder_fields(rudder) -> dict:
    """The rudder's own numbers (a dataclass's fields, and the lift slope where it has one) for the JSON."""
    import dataclasses

    out = dataclasses.asdict(rudder) if dataclasses.is_dataclass(rudder) else {}
    if getattr(rudder, "lift_slope", None) is not None:
        out["lift_slope_per_rad"] = float(rudder.lift_slope)
    return {k: v for k, v in out.items() if isinstance(v, int | float | str | bool)}



def _scenario_names(args) -> list[str]:
    """The scenarios of a subcommand: as given, or those chosen for the hull (``plant.scenarios``)."""
    given = getattr(args, "scenarios", None) or ([args.scenario] if getattr(args, "scenario", None) else None)
    if given:
        return list(given)
    vessel = args.vessel if args.vessel in BUILT_IN else "naval"
    if hasattr(args, "scenarios"):  # horizon-study, compare: every scenario of the hull but the moderate M
        return [n for n, sc in SCENARIOS.items() if sc.vessel == vessel and n != "M"]
    return [default_scenario(vessel)]



def _sailing(args, name: str | None = None, vessel=None):
    """The scenario ``name`` (default ``--scenario``), or the sea of ``--hs/--period/--heading/--speed`` over the
    named scenario's values, at a speed within ``vessel``'s range (default the naval vessel's)."""
    name = args.scenario if name is None else name
    given = {k: getattr(args, k, None) for k in ("hs", "period", "heading", "speed")}
    if all(v is None for v in given.values()):
        return name
    from rhc.studies.operability import sailing_condition

    named = SCENARIOS[name]
    sc = sailing_condition(given["speed"] if given["speed"] is not None else named.speed / KNOT,
                           given["heading"] if given["heading"] is not None else named.sea.heading / DEG,
                           given["hs"] if given["hs"] is not None else named.sea.hs,
                           given["period"] if given["period"] is not None else named.sea.t1, vessel=vessel)
    # The named scenario's spectrum stays: a JONSWAP swell keeps its peak enhancement, and its peak period
    # unless --period gives a new T1.
    tp = named.sea.tp if given["period"] is None else None
    sea = replace(sc.sea, spectrum=named.sea.spectrum, gamma=named.sea.gamma, tp=tp)
    return replace(sc, sea=sea, vessel=named.vessel)



def _sea_block(sc) -> dict:
    sc = SCENARIOS[sc] if isinstance(sc, str) else sc
    # 10 significant digits: 60 deg through radians and back is 60, not 59.99999999999999.
    return {"name": sc.name, "hs_m": sc.sea.hs, "period_s": sc.sea.t1,
            "heading_deg": float(f"{sc.sea.heading / DEG:.10g}"), "speed_kn": float(f"{sc.speed / KNOT:.10g}")}



def _describe(sc) -> str:
    b = _sea_block(sc)
    return (f"{b['name']} (Hs {b['hs_m']:g} m, T1 {b['period_s']:g} s, heading {b['heading_deg']:g} deg, "
            f"{b['speed_kn']:.3g} kn)")



def _describe_preview(base: ExperimentConfig) -> str:
    kind = base.preview
    if kind == "surrogate":
        return f"surrogate, correlation {base.preview_correlation:g}, window {base.preview_window:g} s"
    if kind == "radar":
        lo, hi = base.preview_range
        return (f"radar, cells {lo:g}-{hi:g} m, noise {base.preview_noise:g} of the elevation SD, window "
                f"{base.preview_window:g} s")
    return kind


# The option groups several subcommands share; each subcommand's add_parser adds them where its help lists them.
def add_common(q, realisations):
    q.add_argument("--realisations", type=_int_at_least(1, 1000), default=realisations,
                   help="realisations per scenario")
    q.add_argument("--seed", type=_int_at_least(0), default=0, help="seed of realisation 0 (i uses seed + i)")
    q.add_argument("--duration", type=_window(0.25), default=300.0, help="evaluation window in s")
    q.add_argument("--load-order", type=_load_order, default="auto",
                   help="AR order of each wave load in the RHC's load model, 1..120, or auto (default: 1.5 "
                        "natural roll periods of the hull in control periods, at most 80; rhc.settings)")
    q.add_argument("--identification", type=_window(IDENTIFICATION_MIN), default=None,
                   help="open-loop identification before the evaluation, in s (default: 36 roll periods of "
                        "the hull, rounded to 100 s: 200 s naval, 1000 s container)")
    q.add_argument("--vessel", type=_vessel, default="naval",
                   help="the hull: naval (51.5 m naval vessel), container (Son & Nomoto 175 m container ship) "
                        "or your own hull (a plant.hulls.interface.Vessel) as path/to/file.py:Class or "
                        "module:Class; see 'rrs vessels'")
    q.add_argument("--rudder-limits", type=_rudder_limits, default=None, metavar="DEG,DEG_PER_S",
                   help="rudder magnitude and rate limits in deg and deg/s, at most the hull's own (naval 25,20; "
                        "container 10,5); default the hull's own")
    q.add_argument("--no-check", action="store_true",
                   help="sail the hull even if it fails the loading checks of plant.check_vessel, run first at "
                        "each speed of the command (recorded in the JSON config)")
    q.add_argument("--rudder-area", type=_positive, default=None,
                   help="rudder area in m^2 (default the hull's: naval 2, container 33.04)")
    q.add_argument("--wave-input", choices=("force", "motion"), default=None,
                   help="wave loads on the hull (force, default) or roll added at the output (motion)")
    q.add_argument("--scheduler", type=_scheduler, default="local",
                   help="where the runs go: local (a Dask LocalCluster), tcp://HOST:PORT or tls://HOST:PORT (a "
                        "running Dask scheduler; tls with the certificates of Dask's configuration) or none "
                        "(serially, in this process)")
    q.add_argument("--workers", type=_int_at_least(1, 256), default=None,
                   help="local cluster's worker processes (default: one per core; 1 = in this process)")
    q.add_argument("--json", default=None, help="write config, runs and summary as JSON to this file")
    q.add_argument("--out", default="rrs-results", help="folder for the figures (created if missing)")


def add_preview(q):
    q.add_argument("--preview", choices=PREVIEW_KINDS, default="none",
                   help="wave-load preview for the RHC: none (default), surrogate (a forecast of correlation "
                        "--preview-correlation with the true loads), radar (a virtual wave radar and linear "
                        "sea reconstruction) or exact (the true future loads, a reference)")
    q.add_argument("--preview-correlation", type=_fraction, default=0.93,
                   help="correlation of the surrogate preview with the true loads, in (0, 1] (default 0.93)")
    q.add_argument("--preview-range", type=_range_pair, default=RADAR_RANGE, metavar="NEAR,FAR",
                   help="radar range cells from NEAR to FAR m (default 200,1000)")
    q.add_argument("--preview-noise", type=_positive, default=RADAR_NOISE,
                   help="radar elevation noise SD as a fraction of the sea's elevation SD (default 0.15)")
    q.add_argument("--preview-window", type=_positive, default=ASSIMILATION_WINDOW,
                   help="assimilation window of the radar reconstruction and the surrogate, in s (default 60)")


def add_command_delay(q, what: str):
    q.add_argument("--command-delay", type=int, choices=(0, 1), default=0,
                   help=f"periods between a measurement and its command taking effect: 0 (at once) or 1 (one "
                        f"period later, as in libcosim's fixed-step loop); {what}")


def _one_of(parse):
    def one(text: str) -> list[str]:
        values = parse(text)
        if len(values) != 1:
            raise argparse.ArgumentTypeError(f"{text!r}: one model per run (rrs horizon-study compares several)")
        return values
    return one


def add_disturbance(q, many: bool):
    parse = _choices_list(DISTURBANCE_MODELS)
    q.add_argument("--disturbance", type=parse if many else _one_of(parse), default=["load"],
                   help="RHC disturbance model: load (wave loads through the hull) or slides (the slides' "
                        "output shaping filter)" + ("; a comma list runs each" if many else ""))


def add_sea(q):
    q.add_argument("--hs", type=_positive, default=None, help="significant wave height in m (default: the "
                   "scenario's)")
    q.add_argument("--period", type=_positive, default=None, help="mean wave period T1 in s (default: the "
                   "scenario's)")
    q.add_argument("--heading", type=float, default=None,
                   help="heading in deg from the stern: 0 following, 90 beam, 180 head seas (default: the "
                        "scenario's)")
    q.add_argument("--speed", type=float, default=None,
                   help="ship speed in kn, within the hull's speed range ('rrs vessels'; default: the "
                        "scenario's)")
