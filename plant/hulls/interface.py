"""The vessel interface: what a hull must provide for the simulator, the linearisation and every controller.

Everything in rudder-rhc that needs a ship (simulation, linearisation, identification, the RHC, the autopilot,
the thesis comparators, the clairvoyant bound, operability) talks to it through ``Vessel`` and a rudder object
that the vessel's own methods understand; nothing outside a vessel's module reads a hull-specific attribute.
A hull is one class in one file: the naval vessel (``plant.hulls.naval.NavalVessel``) and the Son & Nomoto
container ship (``plant.hulls.container.ContainerShip``) are the built-in ones; ``plant.hulls.template.LinearHull``
is the hull a user parameterises from main particulars and linear coefficients.

The states a vessel shares with the rest of the package are

- the simulated state ``[u, v, p, r, phi, psi, *extra]`` (m/s, m/s, rad/s, rad/s, rad, rad, then whatever
  the hull's model needs, such as a shaft speed), integrated by ``plant.simulation.ShipSimulator``;
- the lateral state ``[v, p, r, phi, psi]`` at the trim point of a speed, with the *actual* rudder angle
  ``delta`` (rad) and the lateral loads ``[Y, K, N]`` (N, N m, N m) as inputs, which ``plant.hulls.linearize``
  differentiates numerically into the linear model of every controller.

One member is optional: ``deck_point``, the ``(x, z)`` position (m, body axes of the hull's state, z down) where
the motion induced interruptions and the lateral force are measured (``deck_point``); without it they are
measured at ``DECK_POINT``, on the centreline at the origin's station 5 m above it.

The steering machinery (magnitude limit, rate limit, first-order servo) is ``plant.rudder.RudderMachinery``
for every hull; a vessel says which limits and time constant are its own (``machinery``).

Sources: the thesis [Macovez2008], the container ship [SonNomoto1981].
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import os
import sys
import traceback
from collections.abc import Callable
from typing import Protocol, runtime_checkable

import numpy as np

#: ``f(state, delta, Y, K, N) -> d state / dt`` with ``state`` a tuple of floats (the simulated state).
SimulationRHS = Callable[..., tuple]
#: ``f(x_lat, delta, tau) -> d x_lat / dt`` over ``[v, p, r, phi, psi]``, ``tau = [Y, K, N]``.
LateralRHS = Callable[[np.ndarray, float, np.ndarray], np.ndarray]


@runtime_checkable
class Vessel(Protocol):
    """A hull as rudder-rhc uses it.

    What a hull must provide is described in the module docstring, shown below.

    Attributes
    ----------
    name : str
        Short name (``rrs --vessel``).
    length, beam, draught : float
        Main dimensions (m).
    displacement : float
        Displaced volume (m^3).
    GM : float
        Transverse metacentric height (m).
    rho, g : float
        Water density (kg/m^3) and gravity (m/s^2).
    speed_range : tuple of float
        Speeds (m/s) over which the model is valid; every public entry point checks a speed against it.
    source : str
        Where the model comes from and under which licence.
    """

    name: str
    length: float
    beam: float
    draught: float
    displacement: float
    GM: float
    rho: float
    g: float
    speed_range: tuple[float, float]
    source: str

    @property
    def restoring(self) -> float:
        """Linear roll restoring coefficient ``rho g displacement GM`` (N m/rad)."""

    def default_rudder(self):
        """The rudder object this hull is built with (its force model, area, position)."""

    def machinery(self) -> dict:
        """Keyword arguments of ``RudderMachinery``: ``max_angle`` (rad), ``max_rate`` (rad/s) and
        ``time_constant`` (s) of this hull's steering machinery."""

    def simulation_rhs(self, rudder, speed: float) -> tuple[np.ndarray, SimulationRHS]:
        """``(x0, f)``: the simulated state in straight-ahead trim at ``speed`` and its right-hand side
        ``f(state, delta, Y, K, N)``, with the propulsion that holds that speed in calm water."""

    def lateral_rhs(self, rudder, speed: float) -> LateralRHS:
        """The lateral dynamics at the trim point of ``speed`` (module docstring), for the linearisation."""

    def wave_gain(self, rudder, speed: float, heading: float, omega: np.ndarray) -> np.ndarray:
        """Complex wave loads ``[Y, K, N]`` (N, N m, N m) per metre of wave amplitude at ``speed`` (m/s) and
        ``heading`` (rad from the stern: 0 following, pi/2 beam seas), one column per wave frequency of
        ``omega`` (rad/s, shape ``(n,)``): an array of shape ``(3, n)``, which ``plant.sea.wave_loads.WaveLoads``
        turns into load series."""


DECK_POINT = (0.0, -5.0)


def own_rudder(vessel, rudder):
    """``rudder``, or ``vessel.default_rudder()`` for None; a ``ValueError`` naming both types when ``rudder``
    is not of the kind the hull's own methods read (another hull's rudder, such as the naval vessel's
    ``Rudder()`` given to a ``LinearHull``)."""
    own = vessel.default_rudder()
    if rudder is None:
        return own
    if type(rudder) is not type(own):
        raise ValueError(f"rudder is a {type(rudder).__name__}, not the {vessel.name}'s kind "
                         f"({type(own).__name__}): pass the rudder load_vessel returned with the hull, its "
                         f"default_rudder(), or None for that")
    return rudder


def deck_point(vessel) -> tuple[float, float]:
    """Where the MII and the lateral force are measured on ``vessel`` (thesis section 4.2, [Macovez2008]): its
    ``deck_point`` ``(x, z)`` (m, body axes, z down) if it has one, else ``DECK_POINT``; a ``ValueError`` if
    that is not two finite numbers."""
    point = getattr(vessel, "deck_point", DECK_POINT)
    try:
        x, z = (float(c) for c in point)
    except (TypeError, ValueError):
        raise ValueError(f"{type(vessel).__name__}.deck_point must be (x, z) in m, got {point!r}") from None
    if not (np.isfinite(x) and np.isfinite(z)):
        raise ValueError(f"{type(vessel).__name__}.deck_point must be finite (x, z) in m, got {point!r}")
    return x, z


BUILT_IN = {
    "naval": ("plant.hulls.naval", "NavalVessel"),
    "container": ("plant.hulls.container", "ContainerShip"),
}


# Where this package's own code lives: an error is traced back to the first frame outside it (a user's hull).
_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
_PACKAGE_DIRS = tuple(os.path.join(_ROOT, d) + os.sep for d in ("plant", "rhc", "estimation"))
_LIBRARY_DIRS = tuple(os.path.abspath(d) + os.sep for d in {sys.prefix, sys.base_prefix, sys.exec_prefix})


def user_frame(tb) -> traceback.FrameSummary | None:
    """The innermost frame of traceback ``tb`` in a user's code: neither this package nor the Python installation
    (its standard library and site-packages); None if every frame is theirs."""
    for frame in reversed(traceback.extract_tb(tb)):
        path = os.path.abspath(frame.filename)
        if not path.startswith(_PACKAGE_DIRS + _LIBRARY_DIRS) and not frame.filename.startswith("<"):
            return frame
    return None


def describe_error(exc: BaseException, tb=None) -> str:
    """``exc`` as one line, ``Type: message``, followed by where a user's code raised it (``user_frame``).

    Parameters
    ----------
    exc : BaseException
        The exception.
    tb : traceback, optional
        Its traceback, if not ``exc.__traceback__`` (an exception that came back from a Dask worker).

    Returns
    -------
    str
        E.g. ``"ValueError: math domain error (raised at /home/me/opv.py, line 57, in matrices)"``.
    """
    text = f"{type(exc).__name__}: {exc}"
    if isinstance(exc, SyntaxError):
        return f"SyntaxError: {exc.msg} (at {exc.filename}, line {exc.lineno})"
    frame = user_frame(tb if tb is not None else exc.__traceback__)
    return text if frame is None else f"{text} (raised at {frame.filename}, line {frame.lineno}, in {frame.name})"


def load_vessel(name: str):
    """The ``(vessel, rudder)`` pair of a built-in hull, or of a user's class named ``"module:Class"`` or
    ``"path/to/file.py:Class"``.

    Parameters
    ----------
    name : str
        ``"naval"`` (the 51.5 m naval vessel, the default everywhere), ``"container"`` (the Son & Nomoto
        container ship), ``"package.module:ClassName"`` (a module on the Python path or in the current folder)
        or ``"path/to/file.py:ClassName"``: a class that implements ``Vessel`` and builds with no arguments.

    Returns
    -------
    (Vessel, rudder)
        The hull and its ``default_rudder()``.

    Raises
    ------
    ValueError
        One line for an unknown name; a module or file that cannot be found (and where it was looked for); an
        error while importing it or building the class (with the file and line of the user's code that raised
        it); a name that is not a class; a class whose constructor needs arguments (they are named); a class that
        does not implement ``Vessel`` (the missing members are named).
    """
    if not isinstance(name, str) or not name:
        raise ValueError(f"vessel must be a name: one of {sorted(BUILT_IN)} or 'module:Class', got {name!r}")
    if name in BUILT_IN:
        module, cls_name = BUILT_IN[name]
        mod = importlib.import_module(module)
    elif ":" in name:
        module, cls_name = name.rsplit(":", 1)
        mod = _user_module(name, module, cls_name)
    else:
        raise ValueError(f"unknown vessel {name!r}: choose one of {sorted(BUILT_IN)} or give 'module:Class' or "
                         f"'path/to/file.py:Class'")
    cls = getattr(mod, cls_name, None)
    if cls is None:
        classes = sorted(k for k, v in vars(mod).items() if isinstance(v, type) and v.__module__ == mod.__name__)
        raise ValueError(f"vessel {name!r}: {getattr(mod, '__file__', module)} has no {cls_name!r} (its classes: "
                         f"{', '.join(classes) or 'none'})")
    if not callable(cls):
        raise ValueError(f"vessel {name!r}: {cls_name} in {getattr(mod, '__file__', module)} is a "
                         f"{type(cls).__name__}, not a class")
    vessel = _build(name, cls_name, cls)
    check_protocol(vessel)
    try:
        rudder = vessel.default_rudder()
    except Exception as exc:  # noqa: BLE001 - a user's code: reported in one line with its place
        raise ValueError(f"vessel {name!r}: {cls_name}.default_rudder() raised {describe_error(exc)}") from None
    return vessel, rudder


def _user_module(name: str, module: str, cls_name: str):
    """The module of a user's ``"module:Class"`` or ``"path/to/file.py:Class"`` (``load_vessel``)."""
    if module.endswith(".py") or "/" in module or os.sep in module:
        return _module_from_file(name, module)
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name is None or not (module == exc.name or module.startswith(exc.name + ".")):
            raise ValueError(f"vessel {name!r}: importing {module} failed: {describe_error(exc)}") from None
    except Exception as exc:  # noqa: BLE001 - a user's module: reported in one line with its place
        raise ValueError(f"vessel {name!r}: importing {module} failed: {describe_error(exc)}") from None
    # Not on the Python path: the current folder, where a user keeps the hull they are working on (an installed
    # console script, unlike 'python -m', does not put it on the path).
    here = os.getcwd()
    local = os.path.join(here, *module.split("."))
    if os.path.isfile(local + ".py") or os.path.isfile(os.path.join(local, "__init__.py")):
        sys.path.append(here)
        try:
            return importlib.import_module(module)
        except Exception as exc:  # noqa: BLE001 - a user's module: reported in one line with its place
            raise ValueError(f"vessel {name!r}: importing {module} failed: {describe_error(exc)}") from None
        finally:
            sys.path.remove(here)
    raise ValueError(f"vessel {name!r}: cannot import {module}: it is neither on the Python path nor in the current "
                     f"folder ({here}); give the file instead, 'path/to/{module.split('.')[-1]}.py:{cls_name}'")


def _module_from_file(name: str, path: str):
    """The module of a hull's file, imported under the file's name (so that its classes pickle by reference)."""
    path = os.path.abspath(path)
    if not os.path.isfile(path):
        raise ValueError(f"vessel {name!r}: no file {path} (a relative path starts from the current folder "
                         f"{os.getcwd()})")
    stem = os.path.splitext(os.path.basename(path))[0]
    known = sys.modules.get(stem)
    if known is not None and os.path.abspath(getattr(known, "__file__", "") or "") == path:
        return known
    if known is not None and not getattr(known, "_rrs_hull_file", False):
        raise ValueError(f"vessel {name!r}: a module named {stem!r} is already imported from "
                         f"{getattr(known, '__file__', 'elsewhere')}; rename the file")
    spec = importlib.util.spec_from_file_location(stem, path)
    mod = importlib.util.module_from_spec(spec)
    mod._rrs_hull_file = True
    sys.modules[stem] = mod  # a dataclass looks its module up while it is being defined
    # The file's folder on the path while it runs, as Python puts a script's: a hull may import its siblings.
    folder = os.path.dirname(path)
    added = folder not in sys.path
    if added:
        sys.path.append(folder)
    try:
        spec.loader.exec_module(mod)
    except Exception as exc:  # noqa: BLE001 - a user's file: reported in one line with its place
        del sys.modules[stem]
        raise ValueError(f"vessel {name!r}: importing {path} failed: {describe_error(exc)}") from None
    finally:
        if added:
            sys.path.remove(folder)
    return mod


def _build(name: str, cls_name: str, cls):
    """``cls()``, or a one-line ``ValueError`` saying which arguments it needs or what it raised."""
    try:
        params = inspect.signature(cls).parameters.values()
    except (TypeError, ValueError):  # no signature to read (a built-in): calling it tells
        params = ()
    needed = [p.name for p in params if p.default is p.empty
              and p.kind not in (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)]
    if needed:
        raise ValueError(f"vessel {name!r}: {cls_name}() needs arguments ({', '.join(needed)}), but a hull is built "
                         f"with none: give each a default, or name a subclass that sets them")
    try:
        return cls()
    except Exception as exc:  # noqa: BLE001 - a user's code: reported in one line with its place
        raise ValueError(f"vessel {name!r}: {cls_name}() raised {describe_error(exc)}") from None


def check_protocol(vessel) -> None:
    """``ValueError`` naming every member of ``Vessel`` that ``vessel`` lacks."""
    members = ("name", "length", "beam", "draught", "displacement", "GM", "rho", "g", "speed_range", "source",
               "restoring", "default_rudder", "machinery", "simulation_rhs", "lateral_rhs", "wave_gain")
    missing = [m for m in members if not hasattr(vessel, m)]
    if missing:
        raise ValueError(f"{type(vessel).__name__} does not implement plant.hulls.interface.Vessel: missing {missing}")


def check_speed(vessel, speed: float) -> float:
    """``speed`` (m/s) as a float if it lies in ``vessel.speed_range``, else a ``ValueError`` saying the range."""
    lo, hi = vessel.speed_range
    try:
        s = float(speed)
    except (TypeError, ValueError):
        s = float("nan")
    if not (lo <= s <= hi):
        raise ValueError(f"speed {speed!r} m/s lies outside the {vessel.name} model's validity range "
                         f"[{lo:g}, {hi:g}] m/s")
    return s


def wave_gain(vessel, rudder, speed: float, heading: float, omega) -> np.ndarray:
    """``vessel.wave_gain(rudder, speed, heading, omega)`` as a complex ``(3, n)`` array for the ``n`` frequencies
    of ``omega``, or a ``ValueError`` saying the shape it must have (every caller in the package goes through here).

    Parameters
    ----------
    vessel : Vessel
        The hull.
    rudder
        Its rudder.
    speed : float
        Ship speed (m/s).
    heading : float
        Wave heading (rad from the stern).
    omega : array_like
        Wave frequencies (rad/s), shape ``(n,)``.

    Returns
    -------
    ndarray
        ``[Y, K, N]`` per metre of wave amplitude, complex, shape ``(3, n)``.
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    g = np.asarray(vessel.wave_gain(own_rudder(vessel, rudder), speed, heading, w))
    if g.shape != (3, w.size) or not np.issubdtype(g.dtype, np.number) or not np.all(np.isfinite(g)):
        got = f"shape {g.shape}" if g.shape != (3, w.size) else "non-finite or non-numeric values"
        raise ValueError(f"{type(vessel).__name__}.wave_gain(rudder, speed, heading, omega) must return finite "
                         f"complex [Y, K, N] loads of shape (3, n) for the n = {w.size} frequencies of omega (one "
                         f"column each), got {got}")
    return g.astype(complex)
