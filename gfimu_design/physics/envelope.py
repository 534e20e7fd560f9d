"""The motion envelope: the largest specific force, rate and angular acceleration of a design.

The installation bound (10) is evaluated at the envelope's largest values; simulations draw
motion states inside it (uniformly in each ball) or on its boundary (adversarial draws).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .checks import non_negative
from .readings import Motion


@dataclass(frozen=True)
class MotionEnvelope:
    """Largest |W0| (m/s²), largest |ω| (rad/s) and largest |ω̇| (rad/s²) of the motion."""

    specific_force: float
    omega_max: float
    angular_accel: float = 0.0

    def __post_init__(self):
        for name in ("specific_force", "omega_max", "angular_accel"):
            object.__setattr__(self, name, non_negative(getattr(self, name), name))

    def sample(self, rng: np.random.Generator, count: int, on_boundary: bool = False) -> Motion:
        """``count`` motion states drawn uniformly in the envelope's balls (or on their spheres)."""
        return Motion(
            _in_ball(rng, count, self.specific_force, on_boundary),
            _in_ball(rng, count, self.omega_max, on_boundary),
            _in_ball(rng, count, self.angular_accel, on_boundary),
        )


def _in_ball(rng: np.random.Generator, count: int, radius: float, on_sphere: bool) -> np.ndarray:
    """``count`` points uniform in the ball of ``radius`` (or on its sphere), shape (count, 3)."""
    direction = rng.normal(size=(count, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    scale = np.ones((count, 1)) if on_sphere else rng.uniform(size=(count, 1)) ** (1.0 / 3.0)
    return radius * scale * direction
