"""A 120 m ro-pax ferry (twin screw, twin semi-balanced rudders behind the propellers), as a newcomer wrote it
from the own-ship tutorial; held out: no setting was tuned on it.

Numbers as a naval architect would take them from the general arrangement, the stability booklet
(departure condition, full load) and the rudder / steering-gear drawings:

  Lpp 120.0 m, B 21.0 m, T 5.40 m, CB 0.58  ->  volume 7 892 m^3, displacement 8 090 t
  GM (fluid, corrected for free surface) 1.80 m, KG 9.60 m
  natural roll period from the booklet / inclining-experiment roll test: 12.9 s
      (IMO 2008 IS Code C = 0.373 + 0.023 B/T - 0.043 L/100 = 0.411 -> T = 2 C B / sqrt(GM) = 12.9 s)
  roll-decay damping ratio at service speed: 0.06
  two rudders, 8.5 m^2 each (span 3.8 m, chord 2.24 m, geometric AR 1.7), roots close under the hull
      -> effective AR about 2.8; in the propeller races -> slipstream factor 1.25
  steering gear: 35 deg hard over, upgraded electro-hydraulic gear 6 deg/s, servo time constant 0.5 s
  rudder stock 58 m aft of G; centre of rudder pressure 2.2 m below the waterline
  speed range 4-10.5 m/s (8-20 kn); service 18.5 kn
  bridge wing: 38 m forward of G, 17 m above G (z down -> -17)
"""
from dataclasses import dataclass, field
from math import radians

from plant.hulls import LinearHull, TemplateRudder


@dataclass(frozen=True)
class Ferry120(LinearHull):
    name: str = "ferry120"
    length: float = 120.0
    beam: float = 21.0
    draught: float = 5.4
    block_coefficient: float = 0.58
    GM: float = 1.80
    KG: float = 9.60
    speed_range: tuple = (4.0, 10.5)  # m/s
    # k_xx chosen so that the roll period with A44/Ix = 0.2 is the booklet's 12.9 s:
    # k_eff = T sqrt(g GM) / (2 pi) = 8.62 m; k_xx = k_eff / sqrt(1.2) = 7.87 m (0.375 B)
    roll_gyradius: float = 7.87
    roll_added_inertia: float = 0.2
    roll_damping: float = 0.06
    rudder: TemplateRudder = field(default_factory=lambda: TemplateRudder(area=17.0, aspect_ratio=2.8,
                                                                          slipstream=1.25))
    rudder_x: float = -58.0  # m, aft of G
    rudder_z: float = 9.6 - 5.4 + 2.2  # m below G: G is 9.6 above keel, WL 5.4, CoP 2.2 below WL -> 6.4
    max_angle: float = radians(35)
    max_rate: float = radians(6)  # rad/s
    servo_time_constant: float = 0.5  # s
    deck_point: tuple = (38.0, -17.0)  # bridge wing
    source: str = "a 120 m ro-pax ferry written from the docs by a newcomer: plausible booklet numbers, not a real ship"
