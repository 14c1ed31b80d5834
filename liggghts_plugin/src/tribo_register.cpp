/* ----------------------------------------------------------------------
   tribodem: registration of the plugin's styles in a LIGGGHTS 3.8 instance.
------------------------------------------------------------------------- */

#include "tribo_register.h"

#include "fix_tribocharge.h"
#include "lammps.h"
#include "modify.h"
#include "tribo_modify_access.h"

using namespace LAMMPS_NS;

namespace {
Fix *create_fix_tribocharge(LAMMPS *lmp, int narg, char **arg)
{
  return new FixTribocharge(lmp, narg, arg);
}
}  // namespace

extern "C" int tribodem_register(void *lmp)
{
  if (lmp == NULL) return 1;
  LAMMPS *instance = static_cast<LAMMPS *>(lmp);
  tribodem::fix_map(instance->modify)["tribocharge"] = &create_fix_tribocharge;
  return 0;
}
