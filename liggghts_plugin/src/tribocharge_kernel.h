/* ----------------------------------------------------------------------
   tribodem: the condenser charge-transfer law of fix tribocharge, as
   stateless functions (units si).  No LIGGGHTS includes, so a C++ test,
   the Python reference and the fix check the same numbers.

   Model: docs/model.md, after Pei, Wu & Adams (2015), Powder
   Technol. 285:110-122, eqs. (8)-(11); geometric approach to equilibrium
   after Matsusaka et al. (2000).

   Sign convention: a positive dphi = phi_surface - phi_sphere makes the
   sphere charge positive (electrons go to the higher work function).
------------------------------------------------------------------------- */

#ifndef TRIBOCHARGE_KERNEL_H
#define TRIBOCHARGE_KERNEL_H

#include <cmath>

namespace tribodem {
namespace kernel {

static constexpr double EPSILON_0 = 8.8541878128e-12;  // vacuum permittivity [F/m], CODATA 2018
static constexpr double PI = 3.14159265358979323846;

/* Effective radius R* = R1 R2 / (R1 + R2) [m]; written so that swapping the
   arguments gives the bit-identical result (both ranks of a pair agree). */
inline double effective_radius(double r1, double r2)
{
  return (r1 * r2) / (r1 + r2);
}

/* Effective modulus E* = 1 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2) [Pa]. */
inline double effective_modulus(double e1, double nu1, double e2, double nu2)
{
  return 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2);
}

/* Hertz contact area S = pi a^2 with a^2 = R* delta [m^2] (docs/model.md). */
inline double hertz_area(double r_eff, double overlap)
{
  return PI * r_eff * overlap;
}

/* Exponent p of the contact area's modulus dependence S ~ E*^(-p):
   impact (binary collision, delta_max ~ E*^(-2/5)) or quasi-static
   (a^2 ~ (F R* / E*)^(2/3) at given force).  docs/model.md. */
static constexpr double AREA_EXPONENT_IMPACT = 0.4;
static constexpr double AREA_EXPONENT_QUASISTATIC = 2.0 / 3.0;

/* Factor that turns the area simulated with modulus E*_sim into the area the
   real material (E*_real) would show: (E*_real / E*_sim)^(-p) [1]. */
inline double area_correction(double estar_real, double estar_sim, double exponent)
{
  return std::pow(estar_real / estar_sim, -exponent);
}

/* Sphere-wall gain g = k_s S xi z / (eps0 A_sp) [1]: the fraction of the way to
   equilibrium one transfer moves (g > 1 overshoots, g > 2 diverges). */
inline double wall_gain(double k_s, double area, double gap, double image_factor, double a_sp)
{
  return k_s * area * image_factor * gap / (EPSILON_0 * a_sp);
}

/* Sphere-wall transfer to the sphere [C]:
   dq = k_s S (dphi - xi z q / (eps0 A_sp)), dphi = phi_wall - phi_sphere [V]. */
inline double wall_transfer(double q, double a_sp, double area, double k_s, double dphi,
                            double gap, double image_factor)
{
  return k_s * area * (dphi - image_factor * gap / EPSILON_0 * (q / a_sp));
}

/* Equilibrium surface charge density against a wall, sigma = eps0 dphi / (xi z) [C/m^2]. */
inline double equilibrium_charge_density(double dphi, double gap, double image_factor)
{
  return EPSILON_0 * dphi / (image_factor * gap);
}

/* Sphere-sphere gain from inv = 1/A_i + 1/A_j [m^-2], for a pair's many steps (pair_gain). */
inline double pair_gain_inv(double k_s, double area, double gap, double inv)
{
  return k_s * area * gap * inv / EPSILON_0;
}

/* Sphere-sphere gain g = k_s S z (1/A_i + 1/A_j) / eps0 [1] (symmetric in i, j). */
inline double pair_gain(double k_s, double area, double gap, double a_i, double a_j)
{
  return pair_gain_inv(k_s, area, gap, 1.0 / a_i + 1.0 / a_j);
}

/* Sphere-sphere transfer to sphere i [C]:
   dq_i = k_s S ((phi_j - phi_i) - z/eps0 (q_i/A_i - q_j/A_j)).
   Swapping i and j negates the result exactly in IEEE arithmetic, so two ranks
   that each update their own sphere conserve charge bit for bit. */
inline double pair_transfer(double q_i, double a_i, double phi_i, double q_j, double a_j,
                            double phi_j, double area, double k_s, double gap)
{
  return (k_s * area) * ((phi_j - phi_i) - (gap / EPSILON_0) * (q_i / a_i - q_j / a_j));
}

/* Scale applied to a transfer under the gain guard: cap/g when a cap > 0 is set
   and g exceeds it, else 1 [1]. */
inline double gain_cap_scale(double gain, double cap)
{
  return (cap > 0.0 && gain > cap) ? cap / gain : 1.0;
}

/* Rolling renewal (docs/fix_tribocharge.md, keyword rolling_renewal; the rule shared with
   the reference DEM): surface of sphere i that passes through an enduring contact in one
   step [m],
       travel = R |dn - dt (omega x n)|,
   n the unit contact normal of sphere i now (from its centre towards the contact), dn =
   n(now) - n(previous step) [1], omega its angular velocity [rad/s], dt the step [s].
   A sphere rolling without slip on a plane (n fixed, |omega x n| = v/R) gives v dt.
   Calling it with -n and -dn gives the bit-identical result (negation is exact), so both
   spheres of a pair may use one orientation of the normal. */
inline double surface_travel(double r, const double *dn, double dt, const double *omega,
                             const double *n)
{
  const double ex = dn[0] - dt * (omega[1] * n[2] - omega[2] * n[1]);
  const double ey = dn[1] - dt * (omega[2] * n[0] - omega[0] * n[2]);
  const double ez = dn[2] - dt * (omega[0] * n[1] - omega[1] * n[0]);
  return r * std::sqrt(ex * ex + ey * ey + ez * ez);
}

/* Rolled length after which an enduring contact counts as a new collision, F 2a with
   a = sqrt(S / pi) the contact radius of the current area S [m^2]; F the renewal factor. */
inline double renewal_length(double factor, double area)
{
  return factor * 2.0 * std::sqrt(area / PI);
}

}  // namespace kernel
}  // namespace tribodem

#endif
