"""How far one accelerometer's errors can move its reading, one way, in the exact model.

At a motion state, with ``a = a(p)`` the specific force (1) at the nominal position, ``K =
[ω̇]× + ωωᵀ − ω²I`` (``a(p + δp) = a + K·δp`` exactly) and ``k_f = Kᵀf`` for each vector f of
an orthonormal frame (e, u, w) of the accelerometer (u, w ⊥ e), the real unit reads ``(1 +
s)·a(p + δp)·e* + c·a(p + δp) + b + n`` (scale factor s, cross-axis vector c ⊥ e*, bias b,
noise n, position error δp, axis e* tilted from e by an angle θ ≤ ε in any direction: the
residual misalignment is a cone of half-angle ε about the nominal axis, the same for every
axis). Its change is ``δA = a·d + δp·Kᵀ(e + d) + b + n`` with ``d = (1 + s)e* + c − e``, and
at most |δp| ≤ η (δp along ±Kᵀ(e + d))::

    τ·δA ≤ b + kσ + τ·a·d + η·|k_e + Kᵀd|            (τ = ±1, the direction of the change)

The sensing vector: with ``e* = cos θ·e + sin θ·û`` (û ⊥ e), ``(1 + s)e* − e = ((1 + s)cos θ −
1)·e + (1 + s)sin θ·û``, and c ⊥ e* has ``|c·e| ≤ c·sin θ``; so ``|d_e| ≤ s + ε²/2 + c·ε`` and
``|d⊥| ≤ ε + s·ε + c`` (the part of d ⊥ e), and ``|d| ≤ ρ = ε + s + c`` (|e* − e| = 2 sin(θ/2)
≤ θ). Two steps bound the right side, to second order exactly:

* ``|u + x| ≤ |u| + û·x + |x|²/(2|u|)`` with u = k_e, x = Kᵀd, ``|x| ≤ ‖K‖·ρ``; and ``û·Kᵀd =
  q·d`` with ``q = K·k̂_e``, whose frame components are ``(|k_e|, k_u·k̂_e, k_w·k̂_e)``. So
  ``τδA ≤ b + kσ + η|k_e| + (τa + ηq)·d + η(‖K‖ρ)²/(2|k_e|)``.
* ``v·d ≤ G(v) = (s + κ)|v_e| + (ε + c + κ)|v⊥|`` for any v, with ``κ = ε²/2 + (s + c)·ε``
  (from the bounds on d_e and d⊥ above). G is even, so ``(τa + ηq)·d ≤ G(a + τηq)``: the
  cross terms of position with scale factor, cross-axis and misalignment keep their sign, and
  lower the bound where they lower the reading. At first order G is attained: the tilt and
  c both along ±v⊥, s with the sign of ±v_e.

Where |k_e| is small the last term is large; then, from ``|k_e + x| ≤ |k_e| + ‖K‖ρ`` and ``G(a)
≤ G(a + τηq) + ηG(q) ≤ G(a + τηq) + η‖K‖(ρ + 2κ)`` (|q| ≤ ‖K‖), the term is at most
``η‖K‖(2ρ + 2κ)`` instead (:func:`change_bounds` takes the smaller).

The exact largest change over the error box is a maximum over (s, tilt, c) of functions
convex in the parts (a's frame components and the k_f: ``Kᵀ(e + d) = Σ_f (e + d)_f·k_f``), so it
is convex in them: over a polytope of parts it is largest at a vertex, where this bound
holds with ‖K‖ read as the norm of the matrix whose columns are the k_f (for a state, ‖K‖
itself: the frame is orthonormal). G depends on the frame only through |v_e| and |v⊥|, so
any orthonormal frame of the axis will do, whatever its direction.

The paper's misalignment, ``|δλ|, |δμ| ≤ ε`` in the angles of (9), is not a cone: along ±Y
(λ = 0 or π) μ does not move the axis, and elsewhere the box tilts it by up to √2·ε. Its
bound (10), ``|(a, δe)| ≤ |a|·√2·ε``, also holds for the cone (``|(a, δe)| ≤ |a⊥|·ε`` to first
order), with √2 to spare; the joint grade uses the cone's exact first-order term ``ε·|a⊥|``.
"""

from __future__ import annotations

import math

import numpy as np

ROOT_2 = math.sqrt(2.0)


def reach(t: np.ndarray) -> float:
    """ρ = ε + s + c ≥ |d|, how far the errors can move the sensing vector (1 + s)e* + c
    from e (tolerances ``t`` by GAIN_NAMES)."""
    return t[4] + t[1] + t[2]


def curvature(t: np.ndarray) -> float:
    """κ = ε²/2 + (s + c)·ε, what the tilt's second order adds to the gains of v_e and v⊥
    (module docstring; tolerances ``t`` by GAIN_NAMES)."""
    return 0.5 * t[4] * t[4] + (t[1] + t[2]) * t[4]


def change_bounds(force, turns, stiffness, sign, t, directions=(-1.0, 1.0)):
    """Upper bounds (...) on how far the errors of one accelerometer can move its reading
    against (direction −1, lowering the estimate) and along (+1, raising it) ``sign`` (the
    sign of its estimator gain), less the state-free b + kσ (module docstring): a tuple, one
    per direction of ``directions``.

    ``force`` (3, ...): a's components on the frame e, u, w; ``turns`` (9, ...): k_e, k_u,
    k_w (x, y, z each); ``stiffness`` a bound on the norm of the matrix of columns k_f (‖K‖ at a
    state); tolerances ``t`` by GAIN_NAMES (SI). All broadcast against each other."""
    scale, cross, tilt, eta = t[1], t[2], t[4], t[5]
    curve = curvature(t)
    k_e, k_u, k_w = turns[0:3], turns[3:6], turns[6:9]
    size = np.sqrt(k_e[0] * k_e[0] + k_e[1] * k_e[1] + k_e[2] * k_e[2])
    inverse = np.divide(1.0, size, out=np.zeros(np.shape(size)), where=size > 0)
    q_u, q_w = ((k[0] * k_e[0] + k[1] * k_e[1] + k[2] * k_e[2]) * inverse for k in (k_u, k_w))
    spread = reach(t) * stiffness
    rest = eta * (size + np.minimum(np.where(size > 0, 0.5 * spread * spread * inverse, np.inf),
                                    2.0 * (spread + curve * stiffness)))
    return tuple(_gain(force, (direction * eta) * sign, size, q_u, q_w, rest,
                       scale + curve, tilt + cross + curve)
                 for direction in directions)


def _gain(force, step, size, q_u, q_w, rest, along_weight, across_weight):
    """G(a + step·q) + rest (module docstring), in place where the arrays are the size of
    ``force``'s parts (a box's vertices: the temporaries are what takes the time)."""
    total = np.add(force[0], step * size)
    np.abs(total, out=total)
    total *= along_weight
    v_u, v_w = force[1] + step * q_u, force[2] + step * q_w
    np.multiply(v_u, v_u, out=v_u)
    np.multiply(v_w, v_w, out=v_w)
    v_u += v_w
    np.sqrt(v_u, out=v_u)
    v_u *= across_weight
    total += v_u
    total += rest
    return total


def asymmetry(stiffness, t):
    """How much more one accelerometer's errors can move its reading one way than the other
    (the bound of one direction less the other's, at most): ``G(a + ηq) ≤ G(a − ηq) +
    2η·G(q)`` (G is even and subadditive) and ``G(q) ≤ |q|·(ρ + 2κ)``, ``|q| ≤ ‖K‖`` (module
    docstring)."""
    return 2.0 * t[5] * stiffness * (reach(t) + 2.0 * curvature(t))

