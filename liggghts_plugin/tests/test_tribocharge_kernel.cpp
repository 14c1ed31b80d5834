/* Unit test of tribocharge_kernel.h against closed forms (no LIGGGHTS). */

#include <cmath>
#include <cstdio>

#include "tribocharge_kernel.h"

namespace tk = tribodem::kernel;

static int failures = 0;

static void check(const char *what, double got, double want, double rtol)
{
  const double err = std::fabs(got - want) / std::fabs(want);
  std::printf("%-40s got %.12g want %.12g rel.err %.2e\n", what, got, want, err);
  if (!(err <= rtol)) ++failures;
}

int main()
{
  // the paper: equilibrium with the drum 6.13e-6 C/m^2
  const double sigma = tk::equilibrium_charge_density(4.70 - 4.52, 130e-9, 2.0);
  check("equilibrium sigma [C/m^2]", sigma, 8.8541878128e-12 * 0.18 / (2.0 * 130e-9), 1e-13);
  check("equilibrium sigma vs the paper 6.13e-6", sigma, 6.13e-6, 1e-3);

  // one wall transfer moves the fraction g of the way to equilibrium
  const double a_sp = 5.03e-7, area = 1e-10, k_s = 0.02, q0 = 1e-13;
  const double g = tk::wall_gain(k_s, area, 130e-9, 2.0, a_sp);
  const double q1 = q0 + tk::wall_transfer(q0, a_sp, area, k_s, 0.18, 130e-9, 2.0);
  const double q_inf = sigma * a_sp;
  check("wall: (q_inf - q1)/(q_inf - q0) = 1 - g", (q_inf - q1) / (q_inf - q0), 1.0 - g, 1e-9);

  // pair transfer is exactly antisymmetric and moves densities by the pair gain
  const double qi = 3e-13, qj = -1e-13, ai = 4e-8, aj = 6e-8;
  const double d_ij = tk::pair_transfer(qi, ai, 4.52, qj, aj, 4.52, area, k_s, 260e-9);
  const double d_ji = tk::pair_transfer(qj, aj, 4.52, qi, ai, 4.52, area, k_s, 260e-9);
  if (d_ij != -d_ji) {
    std::printf("pair transfer not antisymmetric: %.17g vs %.17g\n", d_ij, d_ji);
    ++failures;
  }
  const double gp = tk::pair_gain(k_s, area, 260e-9, ai, aj);
  const double s0 = qi / ai - qj / aj, s1 = (qi + d_ij) / ai - (qj - d_ij) / aj;
  check("pair: density difference shrinks by 1 - g", s1 / s0, 1.0 - gp, 1e-9);

  // stiffness correction: E* 1000x lower gives (1000)^(2/5) more area on impact
  check("impact area factor", 1.0 / tk::area_correction(1000.0, 1.0, tk::AREA_EXPONENT_IMPACT),
        std::pow(1000.0, 0.4), 1e-14);
  check("cap scale", tk::gain_cap_scale(2.5, 1.0), 0.4, 1e-15);
  // rolling renewal: rolling without slip on a plane (n fixed) passes v dt of surface
  {
    const double r = 2e-4, v = 1.5, dt = 1e-7;
    const double n[3] = {0.0, 0.0, -1.0}, dn[3] = {0.0, 0.0, 0.0};
    const double omega[3] = {0.0, v / r, 0.0};
    check("rolling on a plane: travel = v dt", tk::surface_travel(r, dn, dt, omega, n), v * dt,
          1e-15);
    // co-rotation with the contact (n turns with omega): no surface passes the contact
    const double w[3] = {0.0, 0.0, 300.0}, n0[3] = {1.0, 0.0, 0.0};
    const double n1[3] = {std::cos(300.0 * dt), std::sin(300.0 * dt), 0.0};
    const double dn1[3] = {n1[0] - n0[0], n1[1] - n0[1], n1[2] - n0[2]};
    const double t_co = tk::surface_travel(r, dn1, dt, w, n1);
    std::printf("%-40s got %.3e (want ~0, rotation %.3e m)\n", "co-rotating contact: travel",
                t_co, r * 300.0 * dt);
    if (!(t_co < 1e-3 * r * 300.0 * dt)) ++failures;
    // both spheres of a pair may use one orientation of the normal: bit-identical
    const double m_n[3] = {-n1[0], -n1[1], -n1[2]}, m_dn[3] = {-dn1[0], -dn1[1], -dn1[2]};
    if (tk::surface_travel(r, dn1, dt, omega, n1) != tk::surface_travel(r, m_dn, dt, omega, m_n)) {
      std::printf("surface_travel differs under n -> -n\n");
      ++failures;
    }
    // F 2a with a = sqrt(S/pi): S = pi R delta gives 2 F sqrt(R delta)
    check("renewal length F 2a", tk::renewal_length(1.5, tk::hertz_area(r, 1e-7)),
          1.5 * 2.0 * std::sqrt(r * 1e-7), 1e-14);
  }
  std::printf("%d failure(s)\n", failures);
  return failures == 0 ? 0 : 1;
}
