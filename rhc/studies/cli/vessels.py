"""``rrs vessels``: the built-in hulls, or the loading checks of one (``--check NAME``).
"""

from __future__ import annotations

from plant.hulls.interface import BUILT_IN, load_vessel
from plant.scenarios import SCENARIOS, default_scenario
from plant.units import KNOT, knots_to_ms
from rhc.studies.cli.options import _Formatter, _positive, _vessel, vessel_parameters

# What check_vessel measures, in the units it returns.
CHECK_UNITS = {"trim_acceleration": "m/s^2", "trim_speed_error": "(fraction of the speed)", "roll_period": "s",
               "roll_damping": "(damping ratio)", "first_heel_deg_per_deg": "deg of heel per deg of rudder, at 2 s",
               "steady_heel_deg_per_deg": "deg of heel per deg of rudder, in the turn",
               "slope_ratio": "(beam-sea roll per wave slope)"}


def _particulars(vessel, rudder, speed: float) -> str:
    """What the package reads from the hull, in the units a naval architect checks them in: the speed range in
    both units with its Froude numbers, the machinery, the deck point of the MII, and the settings derived at
    ``speed`` (``rhc.settings``)."""
    import math

    from plant.hulls.interface import deck_point
    from plant.units import DEG
    from rhc.settings import hull_settings

    lo, hi = vessel.speed_range
    fn = [v / math.sqrt(float(vessel.g) * float(vessel.length)) for v in (lo, hi)]
    mach = vessel.machinery()
    s = hull_settings(vessel, rudder, speed)
    x, z = deck_point(vessel)
    return (f"  speed range {lo:g}-{hi:g} m/s ({lo / KNOT:.3g}-{hi / KNOT:.3g} kn), Froude number "
            f"{fn[0]:.2f}-{fn[1]:.2f} at L = {vessel.length:g} m\n"
            f"  steering machinery {mach['max_angle'] / DEG:.4g} deg, {mach['max_rate'] / DEG:.4g} deg/s, servo "
            f"{mach['time_constant']:g} s; MII counted at deck point x = {x:g} m, z = {z:g} m (z down)\n"
            f"  derived at this speed: roll period {s.roll_period:.3g} s, horizon N = {s.horizon}, load model "
            f"AR({s.load_order}), identification {s.identification_time:g} s, warm-up {s.warm_up:g} s")


def cmd_vessels(args, argv) -> int:
    """``rrs vessels``: the built-in hulls, or the checks of one (``--check NAME``)."""
    from plant.hulls.checks import check_vessel

    if args.check:
        vessel, rudder = load_vessel(args.check)
        speed = knots_to_ms(args.speed) if args.speed is not None else 0.5 * sum(vessel.speed_range)
        lo, hi = vessel.speed_range
        if not lo <= speed <= hi:
            raise ValueError(f"--speed {speed / KNOT:g} kn lies outside the {vessel.name} model's speed range "
                             f"{lo / KNOT:.3g}-{hi / KNOT:.3g} kn ({lo:g}-{hi:g} m/s)")
        out = check_vessel(vessel, rudder, speed)
        print(f"{vessel.name} at {speed / KNOT:.3g} kn ({speed:.4g} m/s): every check passed")
        for k, v in out.items():
            print(f"  {k:<26} {v:<10.6g} {CHECK_UNITS.get(k, '')}")
        print(_particulars(vessel, rudder, speed))
        print(_steering(vessel, rudder, speed))
        return 0
    print(f"{'name':<10} {'L [m]':>6} {'GM [m]':>6} {'roll T [s]':>10} {'rudder [deg, deg/s, s]':>24} "
          f"{'speeds [kn]':>13}  source")
    for name in BUILT_IN:
        vessel, rudder = load_vessel(name)
        speed = SCENARIOS[default_scenario(name)].speed
        p = vessel_parameters(vessel, rudder, speed)
        lim = f"{p['max_rudder_deg']:g}, {p['max_rudder_rate_deg_s']:g}, {p['servo_s']:g}"
        rng = f"{vessel.speed_range[0] / KNOT:.3g}-{vessel.speed_range[1] / KNOT:.3g}"
        print(f"{name:<10} {p['length_m']:>6g} {p['GM_m']:>6g} {p['roll_period_s']:>10.1f} {lim:>24} {rng:>13}  "
              f"{vessel.source}")
    print("roll period at each hull's first scenario speed (15 kn naval, 13.6 kn container); a user's hull is "
          "--vessel module:Class or path/to/file.py:Class")
    return 0



def _steering(vessel, rudder, speed: float) -> str:
    """Whether the hull is directionally stable at ``speed``: the poles of its rudder-to-roll plant, the modes
    of its sway-roll-yaw linearisation (the thesis comparators [Macovez2008] are designed on it, and need none
    in the closed right half plane); an unstable mode's e-folding time."""
    from plant.hulls.linearize import rudder_to_roll

    poles = rudder_to_roll(vessel, rudder, speed).poles()
    worst = max(poles, key=lambda z: z.real)
    if worst.real < 0:
        return f"directionally stable at {speed / KNOT:.3g} kn (every sway-roll-yaw mode decays)"
    grows = f", growing e-fold in {1 / worst.real:.3g} s" if worst.real > 0 else ""
    return (f"directionally unstable at {speed / KNOT:.3g} kn (a sway-roll-yaw mode at {worst.real:+.4g} 1/s"
            f"{grows}): rrs run leaves out the thesis comparators, which cannot be designed on it, and an RHC "
            "without --heading-limit may let the heading wander (rrs run warns beyond 20 deg)")


def add_parser(sub, own: dict) -> None:
    """Add this subcommand's parser to ``sub`` (``own``: the usage line's name, for a wrapping script)."""
    vs = sub.add_parser("vessels", help="the built-in hulls (length, GM, roll period, rudder limits, speeds)",
                        formatter_class=_Formatter, **own)
    vs.add_argument("--check", type=_vessel, default=None, metavar="NAME",
                    help="run the loading checks of plant.check_vessel on this hull (naval, container or "
                         "path/to/file.py:Class or module:Class) and print what they measure")
    vs.add_argument("--speed", type=_positive, default=None,
                    help="speed of the checks in kn (default the middle of the hull's speed range)")
