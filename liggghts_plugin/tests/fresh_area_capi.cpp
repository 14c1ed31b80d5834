/* C entry points to fresh_area_kernel.h for the Python cross-check
   (tests/plugin/test_fresh_area_kernel_parity.py loads them with ctypes). */

#include "fresh_area_kernel.h"

namespace fa = tribodem::fresh;

extern "C" {

/* out: grow [m^2], travel [m^2], dv_run [V], new_episode (1/0); point_partner NULL: a wall;
   rule: fa::TRAVEL_PATH (0) or fa::TRAVEL_FOOTPRINT (1) */
void tribo_fresh_area_step(double *state, double partner, double area, double radius,
                           const double *point, const double *point_partner, double dv,
                           int rule, double *out)
{
  const fa::Step s =
    fa::fresh_area_step(state, partner, area, radius, point, point_partner, dv, rule);
  out[0] = s.grow;
  out[1] = s.travel;
  out[2] = s.dv_run;
  out[3] = s.new_episode ? 1.0 : 0.0;
}

void tribo_fresh_area_close(double *state) { fa::fresh_area_close(state); }

double tribo_fresh_area_charge(double k_s, double grow, double travel, double dv_run, double dv)
{
  fa::Step s;
  s.grow = grow;
  s.travel = travel;
  s.dv_run = dv_run;
  s.new_episode = false;
  return fa::fresh_area_charge(k_s, s, dv);
}

void tribo_quat_integrate(double *q, const double *omega, double dt)
{
  fa::quat_integrate(q, omega, dt);
}

void tribo_body_point(const double *q, double r, const double *n, double *p)
{
  fa::body_point(q, r, n, p);
}
}
