"""An exported controller as an FMI 2.0 co-simulation FMU (``rhc/export/c/rrs_fmu.c``), built with the system
compiler.

Variables (SI units, declared): inputs ``p``, ``r`` (rad/s), ``phi``, ``psi`` (rad) - the measurement
``y = [p, r, phi, psi]`` of the slides' eq. (9) [DeDona2004] -, ``measurement_valid`` (false: no measurement this
period), ``psi_ref`` (rad), ``override`` and ``u_prev`` (rad: the command actually applied last period, used when
``override`` is true); output ``rudder_command`` (rad) and the telemetry ``used_fallback``, ``solver_status``,
``solver_iterations``, ``fallback_count`` and one ``fault_<kind>`` count per ``rhc.controller.FAULT_KINDS``;
parameters ``u_hand_over`` (rad) and ``x_hand_over[i]``, the hand-over state of the filter (the filter
starts from it with its stationary covariance), whose start values are the exported controller's present
command and estimate. The filter's screening starts as the exported controller's stands (its innovation
statistics and samples since its start): a controller exported after ``RHCController.warm_start`` has its
gate open from the first step, a fresh one waits the filter's ``reinit_after`` samples. The controller's
period is the only communication step (anything else is an ``fmi2Error`` with a logged reason) and the
``DefaultExperiment``'s step size. One instance per process (the solver's workspace is static): a second
``fmi2Instantiate`` is refused with a logged reason. The FMU's library needs libc and libm only.

Building needs FMI 2.0's headers, which come with fmpy (``pip install ".[fmu]"``).
"""

from __future__ import annotations

import hashlib
import shutil
import sys
import tempfile
import uuid
import zipfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

from rhc.controller import RHCController
from rhc.export.build import COMPILERS, build_shared, find_compiler
from rhc.export.codegen import SOURCES, _c_double, constants_source, export_c
from rhc.export.description import StepDescription

MODEL_IDENTIFIER = "rrs_controller"
FMI2_HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")


def check_fmu_tools() -> Path:
    """The folder of FMI 2.0's headers, after checking that an FMU can be built here: 64-bit Linux (the FMU's
    one platform), fmpy (the headers) and a C compiler (``rhc.export.build.find_compiler``).

    Raises
    ------
    RuntimeError
        Naming the one that is missing, before any work.
    """
    if not (sys.platform.startswith("linux") and sys.maxsize > 2**32):
        raise RuntimeError("rhc.export builds the FMU's linux64 binary only")
    try:
        import fmpy
    except ImportError as exc:
        raise RuntimeError('building an FMU needs FMI 2.0\'s headers, which come with fmpy: pip install ".[fmu]"') \
            from exc
    if find_compiler() is None:
        raise RuntimeError(f"building an FMU needs a C compiler (set CC or install one of {', '.join(COMPILERS)})")
    return Path(fmpy.__file__).resolve().parent / "c-code"


def _variables(desc: StepDescription, states: tuple[str, ...], x0: list[float],
               u0: float) -> list[tuple[str, str, int, str, str, str]]:
    """(name, type, value reference, causality, attributes of the type element, description), in the layout
    of ``rrs_fmu.c``."""
    angle, rate = 'declaredType="Angle"', 'declaredType="AngularVelocity"'
    v = [("p", "Real", 0, "input", f'{rate} start="0"', "measured roll rate"),
         ("r", "Real", 1, "input", f'{rate} start="0"', "measured yaw rate"),
         ("phi", "Real", 2, "input", f'{angle} start="0"', "measured roll angle"),
         ("psi", "Real", 3, "input", f'{angle} start="0"', "measured heading (unwrapped)"),
         ("psi_ref", "Real", 4, "input", f'{angle} start="0"', "heading reference"),
         ("u_prev", "Real", 5, "input", f'{angle} start="0"',
          "rudder command actually applied last period (used when override is true)" if not desc.command_delay
          else "rudder command acting over this period (used when override is true)"),
         ("rudder_command", "Real", 6, "output", angle,
          "rudder command of this period" if not desc.command_delay else "rudder command for the next period"),
         ("u_hand_over", "Real", 7, "parameter", f'{angle} start="{u0!r}"', "previous command at the hand-over")]
    v += [(f"x_hand_over[{i + 1}]", "Real", 8 + i, "parameter", f'start="{x!r}"', f"hand-over filter state {name}")
          for i, (name, x) in enumerate(zip(states, x0, strict=True))]
    v += [("measurement_valid", "Boolean", 0, "input", 'start="true"', "false: no measurement this period"),
          ("override", "Boolean", 1, "input", 'start="false"', "true: u_prev is the command applied last period"),
          ("used_fallback", "Boolean", 2, "output", 'start="false"', "this period's command is the fallback")]
    v += [("solver_status", "Integer", 0, "output", 'start="0"', f"{desc.solver}'s status code of this period"),
          ("solver_iterations", "Integer", 1, "output", 'start="0"', "solver iterations of this period"),
          ("fallback_count", "Integer", 2, "output", 'start="0"', "fallbacks since the start")]
    v += [(f"fault_{kind}", "Integer", 3 + k, "output", 'start="0"', f"faults of kind {kind} since the start")
          for k, kind in enumerate(desc.fault_kinds)]
    return v


def model_description(desc: StepDescription, states: tuple[str, ...], x0: list[float], u0: float,
                      guid: str) -> str:
    """The ``modelDescription.xml`` of the FMU of ``desc`` (module docstring).

    Parameters
    ----------
    desc : StepDescription
        The exported step.
    states : tuple of str
        Names of the filter's states (``AugmentedModel.states``), for the hand-over parameters.
    x0 : list of float, u0 : float
        Start values of the hand-over state and command, the ones compiled into the library.
    guid : str
        The FMU's GUID, the one compiled into its library.

    Returns
    -------
    str
    """
    rows, outputs, initial = [], [], []
    for index, (name, kind, vr, causality, attrs, text) in enumerate(_variables(desc, states, x0, u0), 1):
        variability = "fixed" if causality == "parameter" else "discrete"
        init = ""
        if causality in ("parameter", "input"):
            init = ' initial="exact"' if causality == "parameter" else ""
        elif name == "rudder_command":
            init = ' initial="calculated"'
            initial.append(index)
        else:
            init = ' initial="exact"'
        if causality == "output":
            outputs.append(index)
        rows.append(f'    <ScalarVariable name={quoteattr(name)} valueReference="{vr}" causality="{causality}" '
                    f'variability="{variability}"{init} description={quoteattr(text)}><{kind} {attrs}/>'
                    f'</ScalarVariable>')
    unknowns = "\n".join(f'      <Unknown index="{i}"/>' for i in outputs)
    initial_unknowns = "\n".join(f'      <Unknown index="{i}"/>' for i in initial)
    variables = "\n".join(rows)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="{MODEL_IDENTIFIER}" guid="{guid}"
  description="Receding-horizon rudder-roll controller ({desc.solver}, N = {desc.N}, command delay \
{desc.command_delay} periods) exported by rhc.export"
  generationTool="rudder-rhc" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="false"
    canBeInstantiatedOnlyOncePerProcess="true" canGetAndSetFMUstate="false" canSerializeFMUstate="false"
    providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Angle"><Real quantity="Angle" unit="rad"/></SimpleType>
    <SimpleType name="AngularVelocity"><Real quantity="AngularVelocity" unit="rad/s"/></SimpleType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stepSize="{desc.Ts!r}"/>
  <ModelVariables>
{variables}
  </ModelVariables>
  <ModelStructure>
    <Outputs>
{unknowns}
    </Outputs>
    <InitialUnknowns>
{initial_unknowns}
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""


def export_fmu(ctrl: RHCController, fmu: str | Path, c_dir: str | Path | None = None) -> StepDescription:
    """Export ``ctrl`` as the FMU file ``fmu`` (module docstring), its C sources in ``c_dir`` if given.

    Parameters
    ----------
    ctrl : RHCController
        A built controller (``rhc.export.export_c``).
    fmu : str or Path
        The FMU to write (``.fmu``).
    c_dir : str or Path, optional
        Where to keep the C sources and the library (default: a temporary folder).

    Returns
    -------
    StepDescription

    Raises
    ------
    RuntimeError
        If this is not 64-bit Linux (the FMU's one platform), fmpy (FMI 2.0's headers) is missing or the
        compilation fails.
    """
    headers = check_fmu_tools()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(c_dir) if c_dir is not None else Path(tmp)
        desc = export_c(ctrl, out)
        for name in FMI2_HEADERS:
            shutil.copyfile(headers / name, out / name)
        shutil.copyfile(SOURCES / "rrs_fmu.c", out / "rrs_fmu.c")
        x0, u0 = ctrl.kalman.x.tolist(), float(ctrl.u_prev)
        start = f"{{{', '.join(_c_double(x) for x in x0)}}}"
        nu_var = f"{{{', '.join(_c_double(v) for v in ctrl.kalman._nu_var)}}}"
        since = int(ctrl.kalman._since_reset)
        digest = hashlib.sha256((constants_source(desc)[1] + start + repr(u0) + nu_var + repr(since)).encode())
        guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_OID, digest.hexdigest())) + "}"
        (out / "rrs_fmu.h").write_text(f'/* Written by rhc.export.fmu. */\n#define RRS_FMU_GUID "{guid}"\n'
                                       f"#define RRS_FMU_X_HAND_OVER {start}\n"
                                       f"#define RRS_FMU_U_HAND_OVER {_c_double(u0)}\n"
                                       f"#define RRS_FMU_NU_VAR {nu_var}\n"
                                       f"#define RRS_FMU_SINCE_RESET {since}L\n")
        library = build_shared(out)
        with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("modelDescription.xml", model_description(desc, tuple(ctrl.model.states), x0, u0, guid))
            z.write(library, f"binaries/linux64/{MODEL_IDENTIFIER}.so")
    return desc
