"""Where a hull goes: the vessel interface, its checks and linearisation, and one module per hull.

- ``interface``: the ``Vessel`` protocol every hull implements, ``load_vessel`` and the argument checks;
- ``checks``: ``check_vessel``, what a hull must pass before it sails;
- ``linearize``: the linear model of any hull at a speed;
- ``naval``: the naval vessel, with its force RAO table (``data/``); ``container``: the container ship;
- ``template``: ``LinearHull``, a ship from its main particulars and linear coefficients, which a user's hull
  builds on (it needs nothing of the package but numpy).

Only the template is imported here; the built-in hulls load on first use.
"""

from plant.hulls.template import LinearHull, TemplateRudder, clarke_derivatives, roll_gyradius_for_period

__all__ = ["LinearHull", "TemplateRudder", "clarke_derivatives", "roll_gyradius_for_period"]
