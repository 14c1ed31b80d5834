/* ----------------------------------------------------------------------
   tribodem: access to Modify's private style maps of Debian's LIGGGHTS 3.8.

   LIGGGHTS 3.8 has no `plugin` command and keeps Modify::fix_map and
   Modify::compute_map private.  The C++ standard ([temp.explicit]/12 in
   C++11, [temp.spec.general] in later drafts) waives access checking for
   the names used in an explicit template instantiation, so instantiating a
   template with &Modify::fix_map as a non-type argument yields a
   pointer-to-member without any `#define private public` (which would
   change nothing in the layout but is undefined behaviour and breaks the
   standard library headers).  The friend function defined inside the
   template hands that pointer out.
------------------------------------------------------------------------- */

#ifndef TRIBO_MODIFY_ACCESS_H
#define TRIBO_MODIFY_ACCESS_H

#include <map>
#include <string>

#include "modify.h"

namespace tribodem {

// signatures of LIGGGHTS' (private) creator typedefs in modify.h
typedef LAMMPS_NS::Fix *(*FixCreatorFn)(LAMMPS_NS::LAMMPS *, int, char **);
typedef LAMMPS_NS::Compute *(*ComputeCreatorFn)(LAMMPS_NS::LAMMPS *, int, int, char **);

struct ModifyFixMapTag {
  typedef std::map<std::string, FixCreatorFn> *LAMMPS_NS::Modify::*type;
  friend type member_pointer(ModifyFixMapTag);
};

struct ModifyComputeMapTag {
  typedef std::map<std::string, ComputeCreatorFn> *LAMMPS_NS::Modify::*type;
  friend type member_pointer(ModifyComputeMapTag);
};

template <typename Tag, typename Tag::type Member>
struct PrivateMemberAccess {
  friend typename Tag::type member_pointer(Tag) { return Member; }
};

// the explicit instantiations that name the private members
template struct PrivateMemberAccess<ModifyFixMapTag, &LAMMPS_NS::Modify::fix_map>;
template struct PrivateMemberAccess<ModifyComputeMapTag, &LAMMPS_NS::Modify::compute_map>;

inline std::map<std::string, FixCreatorFn> &fix_map(LAMMPS_NS::Modify *modify)
{
  return *(modify->*member_pointer(ModifyFixMapTag()));
}

inline std::map<std::string, ComputeCreatorFn> &compute_map(LAMMPS_NS::Modify *modify)
{
  return *(modify->*member_pointer(ModifyComputeMapTag()));
}

}  // namespace tribodem

#endif
