/* ----------------------------------------------------------------------
   tribodem: the surface angular velocity of a fix mesh/surface in Debian's
   LIGGGHTS 3.8 (keyword `surface_ang_vel origin ox oy oz axis ax ay az omega W`).

   FixMeshSurface keeps it in private members (angVelFlag_, axis_, origin_, omegaSurf_, omegaStr_;
   omegaSurf_ is re-evaluated in pre_force when W is an equal-style variable) and
   has no public getter.  As in tribo_modify_access.h, an explicit template
   instantiation names the private members (access checking is waived there by the
   C++ standard) and yields pointers-to-member; nothing is redefined.  The layout
   is checked at configure time (cmake/abi_check.cpp reads a known surface_ang_vel
   back through these accessors).
------------------------------------------------------------------------- */

#ifndef TRIBO_MESH_ACCESS_H
#define TRIBO_MESH_ACCESS_H

#include <cmath>

#include "fix_mesh_surface.h"
#include "tribo_modify_access.h"  // PrivateMemberAccess

namespace tribodem {

struct MeshAngVelFlagTag {
  typedef bool LAMMPS_NS::FixMeshSurface::*type;
  friend type member_pointer(MeshAngVelFlagTag);
};

struct MeshAxisTag {
  typedef double (LAMMPS_NS::FixMeshSurface::*type)[3];
  friend type member_pointer(MeshAxisTag);
};

struct MeshOriginTag {
  typedef double (LAMMPS_NS::FixMeshSurface::*type)[3];
  friend type member_pointer(MeshOriginTag);
};

struct MeshOmegaTag {
  typedef double LAMMPS_NS::FixMeshSurface::*type;
  friend type member_pointer(MeshOmegaTag);
};

struct MeshOmegaStrTag {
  typedef char *LAMMPS_NS::FixMeshSurface::*type;
  friend type member_pointer(MeshOmegaStrTag);
};

template struct PrivateMemberAccess<MeshAngVelFlagTag, &LAMMPS_NS::FixMeshSurface::angVelFlag_>;
template struct PrivateMemberAccess<MeshAxisTag, &LAMMPS_NS::FixMeshSurface::axis_>;
template struct PrivateMemberAccess<MeshOriginTag, &LAMMPS_NS::FixMeshSurface::origin_>;
template struct PrivateMemberAccess<MeshOmegaTag, &LAMMPS_NS::FixMeshSurface::omegaSurf_>;
template struct PrivateMemberAccess<MeshOmegaStrTag, &LAMMPS_NS::FixMeshSurface::omegaStr_>;

/* true when the mesh was given `surface_ang_vel` */
inline bool has_surface_ang_vel(LAMMPS_NS::FixMeshSurface *mesh)
{
  return mesh->*member_pointer(MeshAngVelFlagTag());
}

/* the axis as given (not normalised) and the origin [m] of `surface_ang_vel` */
inline const double *surface_axis(LAMMPS_NS::FixMeshSurface *mesh)
{
  return mesh->*member_pointer(MeshAxisTag());
}

inline const double *surface_origin(LAMMPS_NS::FixMeshSurface *mesh)
{
  return mesh->*member_pointer(MeshOriginTag());
}

/* the current rate W [rad/s] (positive: counter-clockwise about the axis) */
inline double surface_omega(LAMMPS_NS::FixMeshSurface *mesh)
{
  return mesh->*member_pointer(MeshOmegaTag());
}

/* the name of the equal-style variable W is taken from (`omega v_NAME`), or NULL when W
   is a number; with a variable, surface_omega() is valid only after the first pre_force */
inline const char *surface_omega_variable(LAMMPS_NS::FixMeshSurface *mesh)
{
  return mesh->*member_pointer(MeshOmegaStrTag());
}

/* Omega_wall = W a / |a| [rad/s] (vector) of a mesh with `surface_ang_vel`, else 0:
   LIGGGHTS sets the node velocities to the tangential part of W (a/|a|) x (node - origin),
   rescaled to its full magnitude (FixMeshSurface::setAngVel). */
inline void surface_angular_velocity(LAMMPS_NS::FixMeshSurface *mesh, double *w)
{
  w[0] = w[1] = w[2] = 0.0;
  if (!has_surface_ang_vel(mesh)) return;
  const double *a = surface_axis(mesh);
  const double mag = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  const double om = surface_omega(mesh);
  for (int d = 0; d < 3; d++) w[d] = om * (a[d] / mag);
}

}  // namespace tribodem

#endif
