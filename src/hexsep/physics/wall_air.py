"""Air near the wall: rotor suction, thrust change and the wash a screen turns along it, numpy.

The wall is the plane y = y_w with its free side y < y_w; rotor i has its hub at p_i (W),
thrust axis n_i (W), thrust T_i = k_f w_i^2 and disc radius R. Distance to the wall
d_i = y_w - p_i,y.

- **Suction** (attraction towards the wall). A rotor draws its inflow like a point sink of
  volume flux Q = pi R^2 v_h, v_h = sqrt(T / (2 rho pi R^2)) (momentum theory). Next to a
  plane wall the flow is that of the sink and its mirror image at 2 d; by Lagally's theorem
  the image's velocity Q / (4 pi (2 d)^2) at the sink pulls it with rho Q u:

      F_s = rho Q^2 / (16 pi d^2) = T R^2 / (32 d^2)            along +y (towards the wall)

  times ``gain`` (the physics sets the law, experiments its size: arXiv 2509.21496 "Wall
  Inspector" identifies a suction force growing with the rotor speed and falling with the
  distance; Conyers et al. 2019 measure the attraction as small next to the thrust). The
  point-sink picture needs d >= R: below ``min_distance`` the force is held at its value
  there; beyond ``cutoff`` it is zero, with a cos^2 taper from 0.75 cutoff.
- **Thrust change**, the rotor's wake blowing at the wall (cos phi = -n_i . e_y > 0): the
  Cheeseman-Bennett image-source law T / T_inf = 1 / (1 - (R / (4 z))^2) with the distance
  along the wake z = d / cos phi (the law is for a wall normal to the axis; oblique wakes
  are an extrapolation), z held at ``min_distance`` or more. Rotors whose wake points away
  from the wall, or ``cutoff`` or more from it, keep their thrust.
- **Wall jet** (the screen's wash). Each rotor's wake is a turbulent round jet (arXiv
  2403.13321: a multirotor's wash is well approximated by one) of outlet speed 2 v_h (the
  far-wake speed of momentum theory) and diameter sqrt(2) R (the contracted slipstream). A
  wake blowing at the wall (cos phi = -n_i . e_y > 0) travels z = d / cos phi along its axis
  to the impingement point p_s = p_i - z n_i, arriving with the free jet's centreline speed
  u_s and half-width b_s (:mod:`hexsep.physics.jet`), and there it does not come back: it
  turns and spreads along the wall as a radial wall jet. At a point q with normal distance
  h = y_w - q_y and tangential distance r from p_s, direction e_r (in the wall, away from
  p_s):

      u(r, h) = u_m(r) exp(-ln 2 (h / delta)^2) e_r,   delta(r) = max(S_w r, b_s)
      u_m(r)^2 = J / (rho pi r delta sqrt(pi / (2 ln 2))),   r held at b_s or more

  with J = rho pi u_s^2 b_s^2 / (2 ln 2) the arriving jet's momentum flux (the Gaussian
  profile's) and u_m^2 fixed by carrying J through every cylinder r around p_s (the outer,
  half-Gaussian layer; the no-slip inner layer and the wall's friction left out), capped at
  u_s. S_w = 0.09 is the radial wall jet's spreading rate (Launder & Rodi 1983 [R]). Far out
  u_m falls as 1 / r and the layer thickens as S_w r, the self-similar radial wall jet. The
  oblique impingement's asymmetry (more of the flux runs downstream) is left out: the flux
  spreads evenly round p_s. Times ``reflection`` (0: no screen; 1: the whole impinging wake
  runs along the wall). The mirror-image jet of the potential-flow picture is not the wash:
  it stands for the wall's blocking, and an impinging jet does not blow back along its axis.
"""

from __future__ import annotations

import math

import numpy as np

from hexsep.physics.jet import LN2, jet_centreline_speed, jet_half_width

WALL_JET_SPREAD = 0.09
"""S_w [-]: half-thickness of a radial wall jet per unit radius (Launder & Rodi 1983 [R])."""


def wall_distances(points_W, wall_y: float) -> np.ndarray:
    """d [m] = y_w - p_y of each point (rows): positive on the free side."""
    return wall_y - np.atleast_2d(np.asarray(points_W, float))[:, 1]


def hover_induced_velocity(thrust, *, air_density: float, rotor_radius: float) -> np.ndarray:
    """v_h [m/s] = sqrt(T / (2 rho pi R^2)) (momentum theory, T >= 0)."""
    area = math.pi * rotor_radius**2
    return np.sqrt(np.maximum(np.asarray(thrust, float), 0.0) / (2.0 * air_density * area))


def suction_force(thrust: float, distance: float, *, rotor_radius: float, gain: float = 1.0,
                  min_distance: float, cutoff: float) -> float:
    """F_s [N] >= 0 towards the wall: gain T R^2 / (32 d^2), d clipped below at min_distance,
    tapered (cos^2) to zero between 0.75 cutoff and cutoff, zero beyond."""
    d = max(distance, min_distance)
    if d >= cutoff:
        return 0.0
    force = gain * thrust * rotor_radius * rotor_radius / (32.0 * d * d)
    start = 0.75 * cutoff
    if d > start:
        force *= math.cos(0.5 * math.pi * (d - start) / (cutoff - start)) ** 2
    return force


def wall_thrust_ratio(distance: float, wake_cosine: float, *, rotor_radius: float,
                      min_distance: float, cutoff: float = math.inf) -> float:
    """T / T_inf of Cheeseman-Bennett, 1 / (1 - (R / 4z)^2), z = d / cos phi; 1 when the
    wake does not point at the wall (cos phi <= 0) or the hub is ``cutoff`` or more from
    it. z is held at min_distance or more."""
    if wake_cosine <= 0.0 or distance >= cutoff:
        return 1.0
    z = max(distance / wake_cosine, min_distance)
    q = rotor_radius / (4.0 * z)
    return 1.0 / (1.0 - q * q)


def mirror_points(points_W, wall_y: float) -> np.ndarray:
    """The points mirrored in the wall plane y = wall_y."""
    p = np.array(np.atleast_2d(points_W), dtype=float)
    p[:, 1] = 2.0 * wall_y - p[:, 1]
    return p


def wall_jet_wash(points_W, hubs_W, axes_W, thrusts, *, wall_y: float, air_density: float,
                  rotor_radius: float, reflection: float, B: float = 5.8, S: float = 0.094,
                  spread: float = WALL_JET_SPREAD) -> np.ndarray:
    """(n, 3) air velocity [m/s] in W at the points from the rotors' wakes turned along the
    wall: reflection * sum over rotors blowing at the wall of their radial wall jets (module
    docstring; wake speed 2 v_h, diameter sqrt 2 R, arriving after z = d / cos phi)."""
    points = np.atleast_2d(np.asarray(points_W, float))
    out = np.zeros_like(points)
    if reflection <= 0.0:
        return out
    hubs = np.atleast_2d(np.asarray(hubs_W, float))
    wakes = -np.atleast_2d(np.asarray(axes_W, float))
    v_h = hover_induced_velocity(thrusts, air_density=air_density, rotor_radius=rotor_radius)
    diameter = math.sqrt(2.0) * rotor_radius
    h = wall_y - points[:, 1]
    for hub, wake, vh in zip(hubs, wakes, np.atleast_1d(v_h), strict=True):
        cosine = wake[1]  # the wake's component along +y, into the wall
        d = wall_y - hub[1]
        if cosine <= 0.0 or d <= 0.0 or vh <= 0.0:
            continue
        z = d / cosine
        u_s = float(jet_centreline_speed(z, u0=2.0 * vh, diameter=diameter, B=B))
        b_s = float(jet_half_width(z, diameter=diameter, S=S))
        impact = hub + z * wake
        tangential = points - impact
        tangential[:, 1] = 0.0  # in the wall's plane
        r = np.sqrt(np.einsum("ij,ij->i", tangential, tangential))
        r_held = np.maximum(r, b_s)
        delta = np.maximum(spread * r_held, b_s)
        kinematic_flux = math.pi * u_s * u_s * b_s * b_s / (2.0 * LN2)  # J / rho
        u_m = np.minimum(u_s, np.sqrt(kinematic_flux / (
            math.pi * r_held * delta * math.sqrt(math.pi / (2.0 * LN2)))))
        speed = np.where(h >= 0.0, u_m * np.exp(-LN2 * (h / delta) ** 2), 0.0)
        direction = tangential / np.maximum(r, 1e-12)[:, None]
        out += speed[:, None] * direction
    return reflection * out
