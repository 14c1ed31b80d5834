/* Configure-time ABI check of Debian's libliggghts.so against its headers.
   Exit 0 and print a one-line summary when the layout we rely on matches. */

#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include <unistd.h>

#include "atom.h"
#include "fix.h"
#include "fix_contact_history_mesh.h"
#include "fix_mesh_surface.h"
#include "fix_multisphere.h"
#include "tri_mesh.h"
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

/* One 2-sphere body resting with its lower sphere 1 % into a 2-triangle plate: after one
   step the members fix tribocharge reads must hold what the deck implies. Files are
   written to the working directory of the check (inside the build tree). */
static int check_mesh_and_multisphere(LAMMPS *lmp)
{
  FILE *stl = std::fopen("abi_plate.stl", "w");
  FILE *sph = std::fopen("abi_spheres.txt", "w");
  if (!stl || !sph) return fail("cannot write abi_plate.stl / abi_spheres.txt");
  std::fprintf(stl, "solid p\nfacet normal 0 0 1\nouter loop\nvertex -1e-3 -1e-3 0\n"
                    "vertex 1e-3 -1e-3 0\nvertex 1e-3 1e-3 0\nendloop\nendfacet\n"
                    "facet normal 0 0 1\nouter loop\nvertex -1e-3 -1e-3 0\nvertex 1e-3 1e-3 0\n"
                    "vertex -1e-3 1e-3 0\nendloop\nendfacet\nendsolid p\n");
  std::fprintf(sph, "0 0 6e-5 1e-4\n0 0 -6e-5 1e-4\n");
  std::fclose(stl);
  std::fclose(sph);
  const char *cmds[] = {
    "neighbor 2e-5 bin",
    "hard_particles yes",
    "fix m1 all property/global youngsModulus peratomtype 8.7e9 2.1e11",
    "fix m2 all property/global poissonsRatio peratomtype 0.3 0.3",
    "fix m3 all property/global coefficientRestitution peratomtypepair 2 0.9 0.9 0.9 0.9",
    "fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.5 0.5 0.5",
    "pair_style gran model hertz tangential history",
    "pair_coeff * *",
    "timestep 1e-9",
    "fix plate all mesh/surface file abi_plate.stl type 2",
    "fix wall all wall/gran model hertz tangential history mesh n_meshes 1 meshes plate",
    "fix pts all particletemplate/multisphere 15485863 atom_type 1 density constant 1500 "
    "nspheres 2 ntry 1000 spheres file abi_spheres.txt scale 1.0 type 1 mass 1.2e-8 "
    "inertia_tensor 5e-17 0 0 9e-17 0 9e-17 use_density",
    "fix pdd all particledistribution/discrete 32452843 1 pts 1.0",
    "region ins block -1e-9 1e-9 -1e-9 1e-9 1.59e-4 1.590001e-4 units box volume_limit 1e-40",
    "fix ins all insert/pack seed 49979687 distributiontemplate pdd insert_every once "
    "overlapcheck no orientation constant 1 0 0 0 region ins particles_in_region 1",
    "fix ms all multisphere",
    "run 2",
  };
  for (unsigned k = 0; k < sizeof(cmds) / sizeof(cmds[0]); ++k) lmp->input->one(cmds[k]);
  Modify *modify = lmp->modify;
  Atom *atom = lmp->atom;
  if (atom->nlocal != 2) return fail("multisphere insertion (expected 2 atoms)");
  for (int i = 0; i < 2; i++) {
    if (atom->radius[i] != 1e-4 || atom->type[i] != 1 || atom->map(atom->tag[i]) != i ||
        std::fabs(std::fabs(atom->x[i][2] - 1.59e-4) - 6e-5) > 1e-6)
      return fail("Atom per-atom arrays (x, radius, type, tag, map)");
  }
  FixMultisphere *ms = static_cast<FixMultisphere *>(modify->fix[modify->find_fix("ms")]);
  if (ms->belongs_to(0) < 0 || ms->belongs_to(0) != ms->belongs_to(1))
    return fail("FixMultisphere::belongs_to");
  FixMeshSurface *plate = static_cast<FixMeshSurface *>(modify->fix[modify->find_fix("plate")]);
  TriMesh *mesh = plate->triMesh();
  if (mesh->sizeLocal() != 2 || mesh->id(0) < 0 || mesh->id(0) > 1) {
    std::printf("TriMesh: %d local + %d ghost triangles, id(0) = %d\n", mesh->sizeLocal(),
                mesh->sizeGhost(), mesh->sizeLocal() > 0 ? mesh->id(0) : -1);
    return fail("TriMesh size or id");
  }
  FixContactHistoryMesh *hist = plate->contactHistory();
  if (hist == NULL) return fail("FixMeshSurface::contactHistory");
  int touching = 0, found_tri = 0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (hist->n_partner(i) == 1) touching++;
    for (int k = 0; k < hist->nneighs(i); k++)
      if (hist->partner(i, k) == 0 || hist->partner(i, k) == 1) found_tri++;
  }
  if (touching != 1 || found_tri != 1) {
    std::printf("contact history: %d spheres with one partner, %d partner slots found\n",
                touching, found_tri);
    return fail("FixContactHistoryMesh partner arrays");
  }
  // fix tribocharge asks only the public FixMeshSurface::surfaceVel() (its mesh_spin keyword
  // carries the spin itself): false for a plain mesh, true with surface_ang_vel
  lmp->input->one("fix spin all mesh/surface file abi_plate.stl type 2 surface_ang_vel "
                  "origin 1e-4 2e-4 3e-4 axis 0.6 0.8 0 omega 3.5");
  FixMeshSurface *spin = static_cast<FixMeshSurface *>(modify->fix[modify->find_fix("spin")]);
  if (plate->surfaceVel() || !spin->surfaceVel()) {
    std::printf("surfaceVel(): plain mesh %d, surface_ang_vel mesh %d\n", plate->surfaceVel(),
                spin->surfaceVel());
    return fail("FixMeshSurface::surfaceVel (velFlag_, angVelFlag_)");
  }
  return 0;
}

int main(int argc, char **argv)
{
  std::setvbuf(stdout, NULL, _IOLBF, 0);  // Error::one aborts without flushing
  MPI_Init(&argc, &argv);
  // argv[1]: scratch directory inside the build tree (CMake runs us from its own cwd)
  if (argc > 1 && chdir(argv[1]) != 0) return fail("cannot enter the scratch directory");
  // screen output stays on stdout (CMake shows it if the check fails; -screen none would
  // crash once a mesh exists)
  char arg0[] = "abi_check", a1[] = "-log", a2[] = "none", a3[] = "-echo", a4[] = "none";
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
    lmp->input->one("newton off");
    lmp->input->one("communicate single vel yes");
    lmp->input->one("atom_style granular");
    lmp->input->one("atom_modify map array");
    lmp->input->one("region box block -2e-3 2e-3 -2e-3 2e-3 -5e-4 1e-3 units box");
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
  if (rc == 0) rc = check_mesh_and_multisphere(lmp);
  if (rc == 0)
    std::printf("\nTRIBO_ABI_OK fix_map has %d styles; Fix, Atom, FixMultisphere, FixMeshSurface (surfaceVel too), "
                "FixContactHistoryMesh and TriMesh layouts ok\n",
                static_cast<int>(fmap.size()));
  std::fflush(stdout);
  delete lmp;
  MPI_Finalize();
  return rc;
}
