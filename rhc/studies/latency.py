"""One period of loop latency: a controller whose command takes effect one period after its measurement.

In ``rrs run``'s loop the command computed from the measurement at ``t_k`` acts from ``t_k`` on (measure, solve,
apply at once: the slides' procedure [DeDona2004]). A co-simulation master that steps every unit at once and
passes outputs on after the step (libcosim's fixed-step algorithm, ``rhc.studies.cosim``), or a control computer
whose computation takes the whole period, applies it from ``t_{k+1}``. ``OnePeriodLate`` puts that latency into
the package's own loop, so that a study (``ExperimentConfig.command_delay``) or a co-simulation's peer compares
like with like; an RHC built with ``command_delay=1`` predicts across it (``rhc.controller``).
"""

from __future__ import annotations


class OnePeriodLate:
    """The command of ``controller``'s step on ``y_k`` returned at step ``k + 1``.

    ``step(y)`` returns the command the wrapped controller computed at the previous sample (at the first,
    ``in_flight``), then steps the controller on ``y``: the order of libcosim's master.

    Parameters
    ----------
    controller
        Any controller of the package's loop (``step(y)``, ``reset``, ``telemetry``).
    in_flight : float, optional
        The command (rad) acting when the loop starts: the last one before the hand-over. Default the
        controller's ``u_prev`` (an RHC's hand-over command), 0 for a controller without one.
    """

    def __init__(self, controller, in_flight: float | None = None) -> None:
        self.controller = controller
        self._late = float(getattr(controller, "u_prev", 0.0) if in_flight is None else in_flight)

    def step(self, y) -> float:
        """Return the command computed at the previous sample; step the controller on ``y``."""
        out, self._late = self._late, float(self.controller.step(y))
        return out

    def reset(self, x0=None) -> None:
        """Reset the controller; the command in flight becomes its (reset) ``u_prev``."""
        self.controller.reset(x0)
        self._late = float(getattr(self.controller, "u_prev", 0.0))

    @property
    def telemetry(self):
        """The wrapped controller's telemetry (``rhc.interface.Telemetry``)."""
        return self.controller.telemetry
