/* Configure-time ABI check of Debian's libliggghts.so against its headers.
   Exit 0 and print a one-line summary when the layout we rely on matches. */

#include <mpi.h>

#include <cstdio>
#include <cstring>

#include "atom.h"
#include "fix.h"
#include "input.h"
#include "lammps.h"
#include "modify.h"
#include "tribo_modify_access.h"

using namespace LAMMPS_NS;

static int fail(const char *what)
{
  std::printf("ABI mismatch: %s\n", what);
  return 1;
}

int main(int argc, char **argv)
{
  MPI_Init(&argc, &argv);
  char arg0[] = "abi_check", a1[] = "-log", a2[] = "none", a3[] = "-screen", a4[] = "none";
  char *args[] = {arg0, a1, a2, a3, a4};
  LAMMPS *lmp = new LAMMPS(5, args, MPI_COMM_WORLD);
  int rc = 0;
  std::map<std::string, tribodem::FixCreatorFn> &fmap = tribodem::fix_map(lmp->modify);
  const char *needed[] = {"multisphere", "wall/gran", "mesh/surface", "contacthistory/mesh",
                          "property/global", "particletemplate/multisphere"};
  for (unsigned k = 0; k < sizeof(needed) / sizeof(needed[0]); ++k)
    if (fmap.find(needed[k]) == fmap.end()) rc = fail(needed[k]);
  if (tribodem::compute_map(lmp->modify).find("wall/gran/local") ==
      tribodem::compute_map(lmp->modify).end())
    rc = fail("compute_map lacks wall/gran/local");
  if (rc == 0) {
    lmp->input->one("units si");
    lmp->input->one("atom_style granular");
    lmp->input->one("atom_modify map array");
    lmp->input->one("region box block 0 1 0 1 0 1 units box");
    lmp->input->one("create_box 2 box");
    lmp->input->one("fix abigrav all gravity 9.81 vector 0 0 -1");
    if (lmp->modify->nfix < 1) rc = fail("Modify::nfix");
    else {
      Fix *f = lmp->modify->fix[lmp->modify->nfix - 1];
      if (std::strcmp(f->id, "abigrav") != 0) rc = fail("Fix::id");
      else if (std::strcmp(f->style, "gravity") != 0) rc = fail("Fix::style");
      else if (f->groupbit != 1) rc = fail("Fix::groupbit");
    }
    if (lmp->atom->ntypes != 2) rc = fail("Atom::ntypes");
    if (!lmp->atom->radius_flag) rc = fail("Atom::radius_flag");
  }
  if (rc == 0)
    std::printf("fix_map has %d styles, Fix/Atom layout ok\n", static_cast<int>(fmap.size()));
  std::fflush(stdout);
  delete lmp;
  MPI_Finalize();
  return rc;
}
