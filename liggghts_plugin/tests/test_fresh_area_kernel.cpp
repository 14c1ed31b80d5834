/* Unit test of fresh_area_kernel.h against closed forms (no LIGGGHTS); the same
   properties as tests/physics/test_fresh_area.py (docs/model.md, "Properties"). */

#include <cmath>
#include <cstdio>
#include <vector>

#include "fresh_area_kernel.h"
#include "tribocharge_kernel.h"

namespace tk = tribodem::kernel;
namespace fa = tribodem::fresh;

static int failures = 0;

static void check(const char *what, double got, double want, double rtol)
{
  const double err = std::fabs(got - want) / std::fabs(want);
  std::printf("%-52s got %.15g want %.15g rel.err %.2e\n", what, got, want, err);
  if (!(err <= rtol)) ++failures;
}

static const double R = 1e-4;                   // sphere radius [m]
static const double K_S = 0.02, DPHI = 0.18;    // [C m^-2 V^-1], [V]
static const double GAP = 130e-9, XI = 2.0;     // [m], [1]
static const double WALL = 0.0;                 // partner id of the wall

/* dV of a wall contact [V]: dphi - xi z q / (eps0 A_sp) */
static double wall_dv(double q, double a_sp)
{
  return tk::wall_transfer(q, a_sp, 1.0, 1.0, DPHI, GAP, XI);
}

int main()
{
  const double down[3] = {0.0, 0.0, -R};
  // (a) one binary impact: areas S_m sin(pi k / n), then a separation; total = S_m and
  // the charge is Eq. 4 with S_m, at a gain of 0.3 (the frozen dV matters)
  {
    const double s_m = 3.7e-10, n = 400;
    const double a_sp = K_S * s_m * XI * GAP / (tk::EPSILON_0 * 0.3);
    double st[fa::STATE_SIZE];
    fa::fresh_area_init(st);
    double q = 1e-15, total = 0.0;
    int episodes = 0;
    for (int k = 1; k < n; k++) {
      const double s = s_m * std::sin(tk::PI * k / n);
      const double dv = wall_dv(q, a_sp);
      const fa::Step step = fa::fresh_area_step(st, WALL, s, std::sqrt(s / tk::PI), down, NULL, dv);
      total += step.grow + step.travel;
      episodes += step.new_episode;
      q += fa::fresh_area_charge(K_S, step, dv);
    }
    fa::fresh_area_close(st);
    check("impact: sum of fresh area = S_m", total, s_m, 1e-12);
    check("impact: dq = Eq. 4 with S_m", q - 1e-15,
          tk::wall_transfer(1e-15, a_sp, s_m, K_S, DPHI, GAP, XI), 1e-12);
    if (episodes != 1) {
      std::printf("impact: %d episodes, expected 1\n", episodes);
      ++failures;
    }
    // (c) chatter at the same spot: 200 re-contacts add nothing
    double extra = 0.0;
    for (int c = 0; c < 200; c++) {
      for (int k = 1; k < 20; k++) {
        const double s = 0.5 * s_m * std::sin(tk::PI * k / 20.0);
        const fa::Step step = fa::fresh_area_step(st, WALL, s, std::sqrt(s / tk::PI), down, NULL,
                                                  0.1);
        extra += step.grow + step.travel;
        episodes += step.new_episode;
      }
      fa::fresh_area_close(st);
    }
    std::printf("%-52s got %.3g (episodes %d)\n", "chatter: fresh area of 200 re-contacts", extra,
                episodes);
    if (extra != 0.0 || episodes != 1) ++failures;
    // a re-contact farther than 2a, or with another partner: its whole area is fresh
    const double s = 0.5 * s_m, a = std::sqrt(s / tk::PI);
    const double far[3] = {2.1 * std::sqrt(s_m / tk::PI), 0.0, -R};
    fa::Step f = fa::fresh_area_step(st, WALL, s, a, far, NULL, 0.1);
    check("re-contact beyond 2a: whole area", f.grow + f.travel, s, 0.0);
    fa::fresh_area_close(st);
    f = fa::fresh_area_step(st, 7.0, s, a, far, NULL, 0.1);
    check("another partner: whole area", f.grow + f.travel, s, 0.0);
    // a re-contact within 2a: only its travel
    fa::fresh_area_close(st);
    const double near[3] = {far[0] + 0.5 * a, 0.0, -R};
    f = fa::fresh_area_step(st, 7.0, 0.5 * s, a, near, NULL, 0.1);
    check("re-contact within 2a: travel (a + a) dL only", f.grow + f.travel, 2.0 * a * 0.5 * a,
          1e-15);
  }
  // (b) rolling without slip on a plate (n fixed, omega = v/R about y): the body-frame
  // point p = R Q^T n, Q integrated from omega, sweeps 2a per unit distance
  {
    const double v = 0.5, dt = 1e-7, a = 2e-6, s0 = tk::PI * a * a;
    const int steps = 20000;  // L = 1 mm
    const double omega[3] = {0.0, v / R, 0.0}, n[3] = {0.0, 0.0, -1.0};
    double q[4] = {1.0, 0.0, 0.0, 0.0}, st[fa::STATE_SIZE], p[3];
    fa::fresh_area_init(st);
    double total = 0.0;
    for (int k = 0; k < steps; k++) {
      if (k > 0) fa::quat_integrate(q, omega, dt);
      fa::body_point(q, R, n, p);
      const fa::Step step = fa::fresh_area_step(st, WALL, s0, a, p, NULL, 0.0);
      total += step.grow + step.travel;
    }
    const double length = v * dt * (steps - 1);
    check("rolling: fresh area = S_0 + 2 a L", total, s0 + 2.0 * a * length, 1e-6);
    check("quaternion stays unit", std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]),
          1.0, 1e-14);
    // turned angle after the roll: q = (cos(th/2), 0, sin(th/2), 0), th = omega t (mod 4 pi)
    check("quaternion: angle turned = omega t", 2.0 * std::atan2(q[2], q[0]),
          std::remainder(v / R * dt * (steps - 1), 4.0 * tk::PI), 1e-6);
    // spinning about the normal (twist) moves no point
    double qt[4] = {1.0, 0.0, 0.0, 0.0}, pt[3], st2[fa::STATE_SIZE];
    fa::fresh_area_init(st2);
    const double twist[3] = {0.0, 0.0, 3000.0};
    double tw = 0.0;
    for (int k = 0; k < 1000; k++) {
      fa::quat_integrate(qt, twist, dt);
      fa::body_point(qt, R, n, pt);
      const fa::Step step = fa::fresh_area_step(st2, WALL, s0, a, pt, NULL, 0.0);
      tw += step.travel;
    }
    std::printf("%-52s got %.3g\n", "twist about the normal: travel", tw);
    if (!(tw < 1e-12 * s0)) ++failures;
  }
  // (b') footprint rule (docs/model.md, "Travel at the footprint's resolution"): the same
  // roll counts 2a per anchor jump, L - r with 0 <= r < 2a; rocking within 2a counts nothing
  {
    const double v = 0.5, dt = 1e-7, a = 2e-6, s0 = tk::PI * a * a;
    const int steps = 20000;  // L = 1 mm in steps of 0.05 um (0.0125 a)
    const double omega[3] = {0.0, v / R, 0.0}, n[3] = {0.0, 0.0, -1.0};
    double q[4] = {1.0, 0.0, 0.0, 0.0}, st[fa::STATE_SIZE], p[3];
    fa::fresh_area_init(st);
    double travel = 0.0;
    for (int k = 0; k < steps; k++) {
      if (k > 0) fa::quat_integrate(q, omega, dt);
      fa::body_point(q, R, n, p);
      travel += fa::fresh_area_step(st, WALL, s0, a, p, NULL, 0.0, fa::TRAVEL_FOOTPRINT).travel;
    }
    const double length = v * dt * (steps - 1);
    std::printf("%-52s got %.15g in [%.15g, %.15g]\n", "footprint roll: travel = 2a (L - r)",
                travel, 2.0 * a * (length - 2.0 * a), 2.0 * a * length);
    if (!(travel <= 2.0 * a * length && travel > 2.0 * a * (length - 2.0 * a))) ++failures;
    double sr[fa::STATE_SIZE], rock = 0.0, rock_path = 0.0, srp[fa::STATE_SIZE];
    fa::fresh_area_init(sr);
    fa::fresh_area_init(srp);
    for (int k = 0; k < 500; k++) {
      const double x = 0.8 * a * std::sin(0.7 * k), pr[3] = {x, 0.0, -R};
      rock += fa::fresh_area_step(sr, WALL, s0, a, pr, NULL, 0.0, fa::TRAVEL_FOOTPRINT).travel;
      rock_path += fa::fresh_area_step(srp, WALL, s0, a, pr, NULL, 0.0, fa::TRAVEL_PATH).travel;
    }
    std::printf("%-52s got %.3g (path rule %.3g)\n", "footprint: rocking within 0.8 a", rock,
                rock_path);
    if (!(rock == 0.0 && rock_path > 0.0)) ++failures;
  }
  // pair: both sides give the same fresh area and exactly opposite charges
  {
    double si[fa::STATE_SIZE], sj[fa::STATE_SIZE];
    fa::fresh_area_init(si);
    fa::fresh_area_init(sj);
    double qi = 2e-15, qj = -1e-15;
    const double ai = 3e-9, aj = 5e-9, zp = 260e-9, s_m = 2e-10;
    for (int k = 1; k < 300; k++) {
      const double s = s_m * std::sin(tk::PI * k / 300.0), a = std::sqrt(s / tk::PI);
      const double pi[3] = {R, 1e-9 * k, 0.0}, pj[3] = {-R, 0.0, 2e-9 * k};
      const double dv = tk::pair_transfer(qi, ai, 4.52, qj, aj, 4.52, 1.0, 1.0, zp);
      const double dvj = tk::pair_transfer(qj, aj, 4.52, qi, ai, 4.52, 1.0, 1.0, zp);
      const fa::Step a1 = fa::fresh_area_step(si, 2.0, s, a, pi, pj, dv);
      const fa::Step a2 = fa::fresh_area_step(sj, 1.0, s, a, pj, pi, dvj);
      const double di = fa::fresh_area_charge(K_S, a1, dv), dj = fa::fresh_area_charge(K_S, a2, dvj);
      if (di != -dj || a1.grow != a2.grow || a1.travel != a2.travel) {
        std::printf("pair step %d: not antisymmetric (%.17g vs %.17g)\n", k, di, dj);
        ++failures;
        break;
      }
      qi += di;
      qj += dj;
    }
    check("pair: charge conserved", qi + qj, 1e-15, 1e-12);
  }
  std::printf("%d failure(s)\n", failures);
  return failures == 0 ? 0 : 1;
}
