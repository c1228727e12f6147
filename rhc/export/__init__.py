"""The controller outside Python: a built ``RHCController`` exported as a self-contained C library.

``describe`` reads the constants of the controller's step (``description``), ``export_c`` writes them, the
solver (OSQP's generated code, or DAQP's C sources for the heading limit: ``daqp_sources``) and the C step as
sources (``codegen``), ``build_shared`` compiles them with the system compiler (``build``), ``CController`` /
``CFilter`` drive the compiled library from Python for testing (``library``), and ``export_fmu`` wraps it as an
FMI 2.0 co-simulation FMU (``fmu``). The C step has the semantics and order of operations of
``RHCController.step`` (the slides' loop [DeDona2004]): measurement screening and gating, the filter's update
and prediction, heading wrap, linear term and bounds, warm start, the solve within the iteration budget, the
projection onto both rudder bounds, the fallback and every fault counter. ``import rhc`` does not import this
package.
"""

from rhc.export.build import build_shared, find_compiler
from rhc.export.codegen import export_c
from rhc.export.description import StepDescription, describe
from rhc.export.fmu import export_fmu
from rhc.export.library import CController, CFilter

__all__ = ["CController", "CFilter", "StepDescription", "build_shared", "describe", "export_c", "export_fmu",
           "find_compiler"]
