/* C entry points to tribocharge_kernel.h for the Python cross-check of
   src/tribodem/physics/charge.py (tests/plugin/test_tribocharge_kernel_parity.py
   loads them with ctypes). */

#include "tribocharge_kernel.h"

namespace tk = tribodem::kernel;

extern "C" {

double tribo_effective_radius(double r1, double r2) { return tk::effective_radius(r1, r2); }

double tribo_effective_modulus(double e1, double nu1, double e2, double nu2)
{
  return tk::effective_modulus(e1, nu1, e2, nu2);
}

double tribo_hertz_area(double r_eff, double overlap) { return tk::hertz_area(r_eff, overlap); }

double tribo_area_exponent(int quasistatic)
{
  return quasistatic ? tk::AREA_EXPONENT_QUASISTATIC : tk::AREA_EXPONENT_IMPACT;
}

double tribo_area_correction(double estar_real, double estar_sim, double exponent)
{
  return tk::area_correction(estar_real, estar_sim, exponent);
}

double tribo_wall_gain(double k_s, double area, double gap, double image_factor, double a_sp)
{
  return tk::wall_gain(k_s, area, gap, image_factor, a_sp);
}

double tribo_wall_transfer(double q, double a_sp, double area, double k_s, double dphi,
                           double gap, double image_factor)
{
  return tk::wall_transfer(q, a_sp, area, k_s, dphi, gap, image_factor);
}

double tribo_equilibrium_charge_density(double dphi, double gap, double image_factor)
{
  return tk::equilibrium_charge_density(dphi, gap, image_factor);
}

double tribo_pair_gain(double k_s, double area, double gap, double a_i, double a_j)
{
  return tk::pair_gain(k_s, area, gap, a_i, a_j);
}

double tribo_pair_transfer(double q_i, double a_i, double phi_i, double q_j, double a_j,
                           double phi_j, double area, double k_s, double gap)
{
  return tk::pair_transfer(q_i, a_i, phi_i, q_j, a_j, phi_j, area, k_s, gap);
}

double tribo_gain_cap_scale(double gain, double cap) { return tk::gain_cap_scale(gain, cap); }

double tribo_surface_travel(double r, const double *dn, double dt, const double *omega,
                            const double *n)
{
  return tk::surface_travel(r, dn, dt, omega, n);
}

double tribo_renewal_length(double factor, double area)
{
  return tk::renewal_length(factor, area);
}
}
