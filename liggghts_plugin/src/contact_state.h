/* ----------------------------------------------------------------------
   tribodem: the per-contact state machine of the collision law of fix
   tribocharge (docs/fix_tribocharge.md; docs/model.md#collision-law,
   #hybrid-correction), as functions on plain arrays (units si).  No
   LIGGGHTS includes: the fix, the C entry points of the trace test
   (liggghts_plugin/tests/contact_state_capi.cpp) and, by the same rules,
   the reference DEM's ChargeTracker (src/tribodem/refdem/charging.py) use
   it; tests/data/contact_trace.json is the event trace both replay.

   One contact is a sphere with a wall mesh, or a sphere-sphere pair seen
   from one of its spheres (each owner of a pair keeps its own copy and
   takes bit-identical decisions: same inputs, the pair normal from the
   lower to the higher atom ID).  Its state is S_m, the largest area since
   the collision began or the last renewal [m^2], and with rolling renewal
   F > 0 the RENEW_SIZE doubles below.  Per step:
     touching  contact_touch: S_m := max(S_m, S); with F > 0 the rolled
               length L += travel (docs/fix_tribocharge.md, rolling renewal)
               and, at L >= F 2a, a renewal: a transfer with S_m, then
               S_m := S, L := 0, RENEWED := 1;
     not       contact_separate (if S_m > 0): a transfer with S_m, then
               the state is cleared.
   Hybrid correction: S_m is kept uncorrected and scaled at the transfer by
   the impact factor for a plain collision (never renewed) and by the
   quasi-static one for a segment that touched a renewal; the renewal
   length uses the quasi-static-corrected area.
   Transfers (dq = k_s S_m dV, Eq. 4 of docs/model.md) all use the charges of
   the start of the step and are applied together at its end; a pair's two
   owners move +dq and -dq (bit-exact antisymmetry, tribocharge_kernel.h).
------------------------------------------------------------------------- */

#ifndef CONTACT_STATE_H
#define CONTACT_STATE_H

#include <cmath>

#include "tribocharge_kernel.h"

namespace tribodem {
namespace contact {

// rolling-renewal state of one contact, RENEW_SIZE doubles (docs/fix_tribocharge.md, Restart)
static const int ROLLED = 0;   // rolled length L since the collision began or renewed [m]
static const int NORMAL = 1;   // 1..3: unit contact normal of the previous step [1]; 0 0 0: none
static const int RENEWED = 4;  // 1: the running collision has renewed (hybrid: quasi-static), 0: not
static const int RENEW_SIZE = 5;

/* A wall contact's overlap-weighted sum of unit vectors to the touched facets defines no
   direction when |sum| <= NORMAL_CANCEL (sum of the overlaps) or is not finite (opposite
   facets cancel, e.g. a sphere centred in a thin slot); as NORMAL_CANCEL of
   src/tribodem/refdem/charging.py. */
static const double NORMAL_CANCEL = 1e-10;

/* Law parameters of the transfers (units si; docs/fix_tribocharge.md keywords). */
struct Law {
  double k_s;           // [C m^-2 V^-1]
  double gap_wall;      // z sphere-wall [m]
  double gap_pair;      // z sphere-sphere [m]
  double image_factor;  // xi [1]
  double gain_cap;      // <= 0: none [1]
};

/* Rolling renewal: factor F (0: off) and the timestep [s]. */
struct Renewal {
  double factor;
  double dt;
};

/* One sphere at a contact for the rolled length: radius [m], angular velocity [rad/s]
   (wall contacts: relative to the wall's surface rotation, omega - Omega_wall). */
struct Roller {
  double radius;
  const double *omega;
};

/* One transfer: charge to the sphere [C] and its gain g [1]. */
struct Transfer {
  double dq;
  double gain;
};

/* Result of one touching step: renewed, and then the S_m its transfer uses [m^2]. */
struct Touch {
  bool renewed;
  double area;
};

/* A new (or finished) contact: no rolled length, no normal, not renewed. */
inline void renew_clear(double *rs)
{
  for (int k = 0; k < RENEW_SIZE; k++) rs[k] = 0.0;
}

/* The contact has stored a previous normal. */
inline bool has_normal(const double *rs)
{
  return !(rs[NORMAL] == 0.0 && rs[NORMAL + 1] == 0.0 && rs[NORMAL + 2] == 0.0);
}

/* Unit wall normal n = nsum / |nsum| from the overlap-weighted sum nsum [m] and the sum of
   the overlaps wsum [m]; false (n untouched) when the sum defines no direction. */
inline bool mean_normal(const double *nsum, double wsum, double *n)
{
  const double len = std::sqrt(nsum[0] * nsum[0] + nsum[1] * nsum[1] + nsum[2] * nsum[2]);
  if (!(len > NORMAL_CANCEL * wsum && std::isfinite(len))) return false;
  n[0] = nsum[0] / len;
  n[1] = nsum[1] / len;
  n[2] = nsum[2] / len;
  return true;
}

/* Index of the slot among n (stride doubles each, the partner id at offset `at`) whose
   partner is `partner`, or n when there is none. */
inline int find_partner(const double *slots, int n, int stride, int at, double partner)
{
  for (int k = 0; k < n; k++)
    if (slots[stride * k + at] == partner) return k;
  return n;
}

/* Rolling update of one touching step (rolling renewal F > 0).  n: the unit normal now,
   NULL if undefined (nothing changes); a: the sphere, b: the partner sphere of a pair (NULL
   for a wall; dL = max(travel_a, travel_b), both with the same n); area_qs: the current
   area [m^2] (hybrid: quasi-static-corrected).  The first step with a normal only stores
   it (L = 0).  Returns true when the renewal is due: L >= F 2a, a = sqrt(area_qs / pi),
   and L > 0. */
inline bool roll(double *rs, const double *n, const Roller &a, const Roller *b,
                 const Renewal &rn, double area_qs)
{
  if (n == 0) return false;
  if (!has_normal(rs)) {
    rs[ROLLED] = 0.0;
  } else {
    const double dn[3] = {n[0] - rs[NORMAL], n[1] - rs[NORMAL + 1], n[2] - rs[NORMAL + 2]};
    double travel = kernel::surface_travel(a.radius, dn, rn.dt, a.omega, n);
    if (b) {
      const double tb = kernel::surface_travel(b->radius, dn, rn.dt, b->omega, n);
      if (travel < tb) travel = tb;  // as std::max(travel, tb)
    }
    rs[ROLLED] += travel;
  }
  rs[NORMAL] = n[0];
  rs[NORMAL + 1] = n[1];
  rs[NORMAL + 2] = n[2];
  return rs[ROLLED] >= kernel::renewal_length(rn.factor, area_qs) && rs[ROLLED] > 0.0;
}

/* One step in which the contact touches with area S [m^2] (hybrid: uncorrected).  rs: the
   renewal state, NULL without rolling renewal (then n, a, b, rn are not read); f_qs: the
   quasi-static factor (hybrid, else 1).  A renewal transfers S_m f_qs (returned), then
   S_m := S, L := 0 and RENEWED := 1. */
inline Touch contact_touch(double &s_max, double *rs, double area, double f_qs,
                           const double *n, const Roller &a, const Roller *b,
                           const Renewal &rn)
{
  Touch t;
  t.renewed = false;
  t.area = 0.0;
  if (area > s_max) s_max = area;
  if (rs == 0 || !roll(rs, n, a, b, rn, area * f_qs)) return t;
  t.renewed = true;
  t.area = s_max * f_qs;  // hybrid: a segment ending at a renewal is quasi-static
  s_max = area;
  rs[ROLLED] = 0.0;
  rs[RENEWED] = 1.0;
  return t;
}

/* The S_m a separation transfers [m^2]: hybrid scales the uncorrected S_m by f_qs for a
   contact that has renewed (rs != NULL and RENEWED), else by f_imp; otherwise S_m. */
inline double separation_area(double s_max, const double *rs, bool hybrid, double f_imp,
                              double f_qs)
{
  if (!hybrid) return s_max;
  const bool renewed = rs != 0 && rs[RENEWED] == 1.0;
  return s_max * (renewed ? f_qs : f_imp);
}

/* A separation: the S_m to transfer (separation_area), and the state cleared. */
inline double contact_separate(double &s_max, double *rs, bool hybrid, double f_imp, double f_qs)
{
  const double area = separation_area(s_max, rs, hybrid, f_imp, f_qs);
  s_max = 0.0;
  if (rs) renew_clear(rs);
  return area;
}

/* Sphere-wall transfer with S_m [m^2], charge q [C] and charged area a_sp [m^2] of the
   sphere at the start of the step, dphi = phi_wall - phi_sphere [V]; gain cap applied. */
inline Transfer wall_collision(const Law &law, double q, double a_sp, double dphi, double s_m)
{
  Transfer t;
  t.gain = kernel::wall_gain(law.k_s, s_m, law.gap_wall, law.image_factor, a_sp);
  t.dq = kernel::wall_transfer(q, a_sp, s_m, law.k_s, dphi, law.gap_wall, law.image_factor) *
         kernel::gain_cap_scale(t.gain, law.gain_cap);
  return t;
}

/* Sphere-sphere transfer to sphere i with S_m [m^2] (charges of the start of the step);
   swapping i and j negates dq exactly and keeps the gain. */
inline Transfer pair_collision(const Law &law, double q_i, double a_i, double phi_i, double q_j,
                               double a_j, double phi_j, double s_m)
{
  Transfer t;
  t.gain = kernel::pair_gain(law.k_s, s_m, law.gap_pair, a_i, a_j);
  t.dq = kernel::pair_transfer(q_i, a_i, phi_i, q_j, a_j, phi_j, s_m, law.k_s, law.gap_pair) *
         kernel::gain_cap_scale(t.gain, law.gain_cap);
  return t;
}

/* A pair is counted once (gain overshoots): by its owner with the lower atom ID. */
inline bool counts_pair(double id_self, double id_other)
{
  return id_self < id_other;
}

}  // namespace contact
}  // namespace tribodem

#endif
