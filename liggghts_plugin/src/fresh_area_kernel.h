/* ----------------------------------------------------------------------
   tribodem: the fresh-area charge law (docs/model.md, "Fresh-area law") as a
   stateless state machine, and the orientation quaternion it needs (units si).
   No LIGGGHTS includes; mirrors src/tribodem/physics/fresh_area.py exactly
   (same names, argument order, state layout and floating-point operations).

   Per step and contact episode:
       dS_grow   = max(0, S - S_max)                  [m^2]
       dS_travel = (a_prev + a) dL,  dL = |p - p_prev|  [m^2]   (TRAVEL_PATH)
       dS_travel = (a_A + a) d if d >= 2 max(a_A, a), else 0   (TRAVEL_FOOTPRINT)
       dq = k_s (dS_grow dV_run + dS_travel dV)        [C]
   S the real-modulus contact area (impact correction while loading), a the
   real-modulus contact radius from the elastic force, p the contact point
   R n in the sphere's body frame, dV_run the dV frozen at the first step of
   a growth run.  A re-contact with the same partner within 2 max(a_prev, a)
   of the previous point (pairs: both spheres' points) continues the episode.
   Footprint rule (docs/model.md, "Travel at the footprint's resolution"): d is
   the distance from the episode's anchor p_A (pairs: the larger of both
   spheres'), and the anchor moves to (p, q, a) each time travel counts.
------------------------------------------------------------------------- */

#ifndef FRESH_AREA_KERNEL_H
#define FRESH_AREA_KERNEL_H

#include <cmath>

namespace tribodem {
namespace fresh {

// layout of one episode's state, STATE_SIZE doubles (docs/model.md, "Restart state")
static const int OPEN = 0;           // 1: touching at the last step, 0: separated
static const int GROWING = 1;        // 1: a growth run is running
static const int PARTNER = 2;        // partner id >= 0, -1: none
static const int S_MAX = 3;          // largest area of the episode [m^2]
static const int A_LAST = 4;         // contact radius at the last touching step [m]
static const int DV_RUN = 5;         // dV frozen at the first step of the growth run [V]
static const int POINT = 6;          // 6..8 last contact point of the sphere, body frame [m]
static const int POINT_PARTNER = 9;  // 9..11 the partner sphere's, its body frame [m] (walls: 0)
static const int ANCHOR = 12;          // 12..14 anchor point of the sphere, body frame [m]
static const int ANCHOR_PARTNER = 15;  // 15..17 the partner sphere's anchor, its body frame [m]
static const int A_ANCHOR = 18;        // contact radius at the anchor [m]
static const int STATE_SIZE = 19;

// travel rule, the last argument of fresh_area_step (Python: TRAVEL_PATH, TRAVEL_FOOTPRINT)
static const int TRAVEL_PATH = 0;       // (a_prev + a) |p - p_prev| every touching step
static const int TRAVEL_FOOTPRINT = 1;  // (a_A + a) d at each jump d >= 2 max(a_A, a)

/* Fresh area of one contact in one step. */
struct Step {
  double grow;       // dS_grow [m^2]
  double travel;     // dS_travel [m^2]
  double dv_run;     // dV of the growth part [V]
  bool new_episode;  // this step started a new episode
};

/* State of a key without an episode: closed, no partner, zero areas. */
inline void fresh_area_init(double *state)
{
  for (int k = 0; k < STATE_SIZE; k++) state[k] = 0.0;
  state[PARTNER] = -1.0;
}

inline double distance3(const double *p, const double *q)
{
  const double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

/* Advance one touching contact by one step (state updated in place).
   partner >= 0; area S [m^2]; radius a [m]; point p [m]; point_partner the
   partner sphere's point or NULL for a wall [m]; dv the dV at the start of
   the step as seen from the sphere [V]; rule TRAVEL_PATH or TRAVEL_FOOTPRINT
   (both keep the anchor; only the footprint rule counts travel from it). */
inline Step fresh_area_step(double *state, double partner, double area, double radius,
                            const double *point, const double *point_partner, double dv,
                            int rule = TRAVEL_PATH)
{
  static const double ORIGIN[3] = {0.0, 0.0, 0.0};
  const double *q = point_partner ? point_partner : ORIGIN;
  const bool same = state[PARTNER] == partner;
  double moved = 0.0;
  if (same) {
    const double mp = distance3(point, state + POINT);
    const double mq = distance3(q, state + POINT_PARTNER);
    moved = mq > mp ? mq : mp;  // as Python's max(mp, mq)
  }
  const double a_reach = state[A_LAST] > radius ? state[A_LAST] : radius;
  const bool cont = same && (state[OPEN] == 1.0 || moved <= 2.0 * a_reach);
  bool jump = !cont;  // the anchor moves to this step's point(s)
  double travel = 0.0;
  if (cont) {
    if (rule == TRAVEL_PATH)
      travel = (state[A_LAST] + radius) * moved;  // trapezoid of the integral of 2a dL
    // docs/model.md, "Travel at the footprint's resolution": distance from the anchor
    const double dp = distance3(point, state + ANCHOR);
    const double dq = distance3(q, state + ANCHOR_PARTNER);
    const double d = dq > dp ? dq : dp;  // as Python's max(dp, dq)
    const double a_anchor = state[A_ANCHOR] > radius ? state[A_ANCHOR] : radius;
    jump = d >= 2.0 * a_anchor;
    if (jump && rule == TRAVEL_FOOTPRINT) travel = (state[A_ANCHOR] + radius) * d;
  } else {
    state[PARTNER] = partner;
    state[S_MAX] = 0.0;
    state[GROWING] = 0.0;
  }
  if (jump) {
    for (int k = 0; k < 3; k++) {
      state[ANCHOR + k] = point[k];
      state[ANCHOR_PARTNER + k] = q[k];
    }
    state[A_ANCHOR] = radius;
  }
  double grow = 0.0;
  if (area > state[S_MAX]) {
    if (state[GROWING] != 1.0) {  // first step of a growth run: freeze dV
      state[DV_RUN] = dv;
      state[GROWING] = 1.0;
    }
    grow = area - state[S_MAX];
    state[S_MAX] = area;
  } else {
    state[GROWING] = 0.0;
  }
  state[OPEN] = 1.0;
  state[A_LAST] = radius;
  for (int d = 0; d < 3; d++) {
    state[POINT + d] = point[d];
    state[POINT_PARTNER + d] = q[d];
  }
  Step s;
  s.grow = grow;
  s.travel = travel;
  s.dv_run = state[DV_RUN];
  s.new_episode = !cont;
  return s;
}

/* A separation: the contact did not touch this step.  The episode is kept so
   that a re-contact within 2a continues it; the growth run ends. */
inline void fresh_area_close(double *state)
{
  state[OPEN] = 0.0;
  state[GROWING] = 0.0;
}

/* Charge the sphere gains from one step of one contact [C] (the partner loses
   it): k_s (dS_grow dV_run + dS_travel dV); negating dV and dV_run negates it
   exactly. */
inline double fresh_area_charge(double k_s, const Step &step, double dv)
{
  return k_s * step.grow * step.dv_run + k_s * step.travel * dv;
}

/* ---------------------------------------------------------------------
   orientation quaternion q = (w, x, y, z), body to space
   --------------------------------------------------------------------- */

/* q <- normalize(q + dt/2 (0, omega) (x) q), omega the space-frame angular
   velocity [rad/s], dt [s].  A zero q (a state never set) is taken as identity. */
inline void quat_integrate(double *q, const double *omega, double dt)
{
  if (q[0] == 0.0 && q[1] == 0.0 && q[2] == 0.0 && q[3] == 0.0) q[0] = 1.0;
  const double h = 0.5 * dt;
  const double wx = omega[0], wy = omega[1], wz = omega[2];
  // (0, w) (x) (q0, qv) = (-w.qv, q0 w + w x qv)
  const double d0 = -(wx * q[1] + wy * q[2] + wz * q[3]);
  const double d1 = q[0] * wx + (wy * q[3] - wz * q[2]);
  const double d2 = q[0] * wy + (wz * q[1] - wx * q[3]);
  const double d3 = q[0] * wz + (wx * q[2] - wy * q[1]);
  double n0 = q[0] + h * d0, n1 = q[1] + h * d1, n2 = q[2] + h * d2, n3 = q[3] + h * d3;
  const double norm = std::sqrt(n0 * n0 + n1 * n1 + n2 * n2 + n3 * n3);
  q[0] = n0 / norm;
  q[1] = n1 / norm;
  q[2] = n2 / norm;
  q[3] = n3 / norm;
}

/* out = R(q) v (body to space) [same unit as v]; a zero q acts as identity. */
inline void quat_rotate(const double *q, const double *v, double *out)
{
  double w = q[0], x = q[1], y = q[2], z = q[3];
  if (w == 0.0 && x == 0.0 && y == 0.0 && z == 0.0) w = 1.0;
  // t = 2 qv x v; out = v + w t + qv x t
  const double tx = 2.0 * (y * v[2] - z * v[1]);
  const double ty = 2.0 * (z * v[0] - x * v[2]);
  const double tz = 2.0 * (x * v[1] - y * v[0]);
  out[0] = v[0] + w * tx + (y * tz - z * ty);
  out[1] = v[1] + w * ty + (z * tx - x * tz);
  out[2] = v[2] + w * tz + (x * ty - y * tx);
}

/* out = R(q)^T v (space to body). */
inline void quat_rotate_inverse(const double *q, const double *v, double *out)
{
  double c[4] = {q[0], -q[1], -q[2], -q[3]};
  if (q[0] == 0.0 && q[1] == 0.0 && q[2] == 0.0 && q[3] == 0.0) c[0] = 1.0;
  quat_rotate(c, v, out);
}

/* Contact point of a sphere of radius r [m] in its body frame: r R(q)^T n, n the
   unit vector from its centre towards the contact (space frame) [m]. */
inline void body_point(const double *q, double r, const double *n, double *p)
{
  double b[3];
  quat_rotate_inverse(q, n, b);
  p[0] = r * b[0];
  p[1] = r * b[1];
  p[2] = r * b[2];
}

}  // namespace fresh
}  // namespace tribodem

#endif
