"""Section 4.1: the blade (station table) and its rigid-element model and modes.

>>> from rotorrandom import Blade
>>> blade = Blade.uniform(1.0, 1.0, 1.0, rotor_speed=0.0)
>>> model = blade.discretize(200)
>>> print(f"{model.natural_frequencies()[0]:.4f}")   # 1.8751^2 = 3.5160, O(1/m^2)
3.5160
"""

from rotorrandom.blade.definition import Blade
from rotorrandom.blade.elements import ElementModel
from rotorrandom.blade.forward_flight import forward_flight_rms, forward_flight_system
from rotorrandom.blade.modes import fan_diagram, mode_table

__all__ = [
    "Blade",
    "ElementModel",
    "fan_diagram",
    "forward_flight_rms",
    "forward_flight_system",
    "mode_table",
]
