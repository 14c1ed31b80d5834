/* ----------------------------------------------------------------------
   tribodem: fix tribocharge for Debian's LIGGGHTS 3.8 (units si).

   Per collision (first touch to separation) of a primary sphere with a
   primary sphere of another body, or with a wall mesh, the largest Hertz
   contact area S_m is tracked and the charge
       dq = k_s S_m dV                         (docs/model.md)
   moves once, at separation.  The law itself is in tribocharge_kernel.h;
   this file only moves data.

   Parallel scheme (newton off is required): a pair with a ghost partner
   appears in the neighbour lists of both owning ranks, so each rank tracks
   the collision for its own sphere and applies only its own increment.  The
   pair transfer is exactly antisymmetric (tribocharge_kernel.h), so no
   increments need to be sent back; charges are forward-communicated every
   step before they are read.

   Per-atom row layout of state_ (ncol_ doubles, migrated and restarted):
     0 q [C] | 1 wall collisions | 2 pair collisions |
     3 S_m of the last finished wall collision [m^2] | 4 its largest overlap [m] |
     col_wall_area_ + m: largest area of the running collision with mesh m [m^2] |
     col_wall_overlap_ + m: its largest overlap [m] |
     col_npartner_: number of running sphere-sphere collisions |
     col_partner_ + 2k, +2k+1: partner tag, largest area so far [m^2]
   and, only with rolling_renewal F > 0 (ncol_base_ = the row length above):
     col_wall_renew_ + 4m: rolled length L [m] of the running collision with mesh m,
       + 1..3: its contact normal of the previous step (0 0 0: none yet; 2n with
       stiffness_correction hybrid once the contact has renewed) |
     col_pair_renew_ + 4k: the same for partner slot k (normal from the lower to the higher tag)
   and, only with law fresh_area (fresh_; excludes rolling renewal):
     col_quat_ + 0..3: orientation quaternion (w x y z), integrated from omega each step |
     col_fresh_wall_ + 12m: episode state of mesh m (fresh_area_kernel.h, partner id m+1) |
     col_fresh_pair_ + 12k: episode state of pair slot k (partner tag in its field PARTNER),
       col_npartner_ counting the slots in use

   law fresh_area (docs/fix_tribocharge.md): every touching contact each step calls
   fresh_area_step with S = pi R* delta f_imp and a = sqrt(R* delta f_qs) (real modulus), the
   contact point R Q^T n in the body frame (walls with surface_ang_vel: the co-rotating
   frame), dV from the charges at the start of the step; dq = k_s (dS_grow dV_run +
   dS_travel dV) at once.  Pair episodes are dropped beyond r_i + r_j + skin.

   Rolling renewal (keyword rolling_renewal F): each step a contact persists, the surface
   rolled through it, L += R |dn - dt (omega x n)| (pair: the larger of both spheres), and
   when L >= F 2a (a = sqrt(S/pi), S the current area) the charge moves as at a separation
   with the S_m so far, then S_m = S, L = 0.  With F = 0 none of this code runs.
   stiffness_correction hybrid (docs/model.md#hybrid-correction): S_m is kept uncorrected
   and scaled at the transfer, by the impact factor for a plain collision and by the quasi-static one for a
   segment that touched a renewal (flag: the stored previous normal of a renewed contact
   is 2n, see touched_renewal); the renewal length uses the quasi-static-corrected area.
   Wall contacts with a static mesh that has `surface_ang_vel`
   (docs/model.md#walls-with-a-surface-angular-velocity): omega is replaced by omega - Omega_wall, Omega_wall = W a/|a| read from
   the fix mesh/surface (tribo_mesh_access.h); its facets stand for the drum in the
   co-rotating frame.  Moving meshes (fix move/mesh) and `surface_vel`: Omega_wall = 0.
------------------------------------------------------------------------- */

#include "fix_tribocharge.h"

#include <mpi.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_contact_history_mesh.h"
#include "fix_mesh_surface.h"
#include "fix_multisphere.h"
#include "fix_neighlist_mesh.h"
#include "fix_property_global.h"
#include "force.h"
#include "input.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "pair.h"
#include "tri_mesh.h"
#include "update.h"
#include "variable.h"

#include "fresh_area_kernel.h"
#include "tribo_mesh_access.h"
#include "tribocharge_kernel.h"

using namespace LAMMPS_NS;
namespace tk = tribodem::kernel;
namespace fa = tribodem::fresh;

namespace {
const int COL_Q = 0;
const int COL_NWALL = 1;
const int COL_NPAIR = 2;
const int COL_LAST_AREA = 3;
const int COL_LAST_OVERLAP = 4;
const int N_OUTPUT_COLS = 5;
// global vector (0-based here, f_tribo[k+1] in a deck): [0..5] charges, counts, gain record,
// [6] wall renewals, [7] pair renewals, then the charge of each mesh, so every fixed column
// keeps its index whatever n_meshes is (src/tribodem/tribo_columns.py names them)
const int IDX_WALL_RENEW = 6;
const int IDX_PAIR_RENEW = 7;
const int N_GLOBAL_FIXED = 8;
const double RESTART_VERSION = 1.0;     // global restart layout without renewal counts
const double RESTART_VERSION_RENEW = 2.0;  // ... with the renewal counts appended
const double RESTART_VERSION_FRESH = 3.0;  // ... and the meshes' frame quaternions (law fresh_area)
const int N_QUAT = 4;                     // doubles of a quaternion
const int N_RENEW = 4;                    // renewal doubles per mesh and per partner slot

/* stiffness_correction hybrid: a contact that renewed at least once stores its previous
   normal scaled by 2 (exact in binary floating point), so the flag "this segment touched a
   renewal" travels with the row (exchange, restart) without a new column.  rs: the 4
   renewal doubles of one contact. */
inline bool touched_renewal(const double *rs)
{
  return rs[1] * rs[1] + rs[2] * rs[2] + rs[3] * rs[3] > 2.0;
}
/* rolling renewal, wall contacts: the overlap-weighted sum of the unit vectors to the touched
   facets defines no direction when it cancels (a sphere between opposite facets of one mesh,
   e.g. centred in a thin slot): if |sum| <= NORMAL_CANCEL * (sum of the overlaps), or it is
   not finite, the step makes no rolling update (L, the stored normal and the renewal check are
   left alone; S_m still grows).  Same rule in the reference DEM (docs/refdem.md). */
const double NORMAL_CANCEL = 1e-10;
// paper values (Pei et al. 2015, Table 3), used when a keyword is omitted
const double DEFAULT_GAP_WALL = 130e-9;      // [m]
const double DEFAULT_GAP_PARTICLE = 260e-9;  // [m]
const double DEFAULT_IMAGE_FACTOR = 2.0;     // conductive wall [1]
}  // namespace

/* ---------------------------------------------------------------------- */

FixTribocharge::FixTribocharge(LAMMPS *lmp, int narg, char **arg) :
  Fix(lmp, narg, arg),
  k_s_(-1.0), gap_wall_(DEFAULT_GAP_WALL), gap_pair_(DEFAULT_GAP_PARTICLE),
  image_factor_(DEFAULT_IMAGE_FACTOR), gain_cap_(0.0), renew_factor_(0.0), renew_(false),
  fresh_(false), stiffness_mode_(STIFF_NONE),
  ntypes_(0), nmesh_(0), init_charge_pending_(false), fix_ms_(NULL), warned_no_history_(false),
  ncol_(0), nmax_(0), col_wall_area_(0), col_wall_overlap_(0), col_npartner_(0), col_partner_(0),
  ncol_base_(0), col_wall_renew_(0), col_pair_renew_(0), col_quat_(0), col_fresh_wall_(0),
  col_fresh_pair_(0), state_(NULL), flags_(NULL),
  n_wall_base_(0.0), n_wall_part_(0.0), n_pair_base_(0.0), n_pair_part_(0.0),
  gmax_base_(0.0), gmax_part_(0.0), n_over_base_(0.0), n_over_part_(0.0),
  n_wall_renew_base_(0.0), n_wall_renew_part_(0.0), n_pair_renew_base_(0.0),
  n_pair_renew_part_(0.0), reduced_valid_(false), n_over_warned_(0)
{
  if (!atom->radius_flag)
    error->fix_error(FLERR, this, "requires per-atom radius (atom_style granular)");
  n_lost_part_ = 0.0;
  uniform_pair_factor_ = 1.0;
  hybrid_ = false;
  ntypes_ = atom->ntypes;
  parse_args(narg, arg);

  col_wall_area_ = N_OUTPUT_COLS;
  col_wall_overlap_ = col_wall_area_ + nmesh_;
  col_npartner_ = col_wall_overlap_ + nmesh_;
  col_partner_ = col_npartner_ + 1;
  ncol_base_ = col_partner_ + 2 * MAXPARTNER;
  ncol_ = ncol_base_;
  renew_ = renew_factor_ > 0.0;
  if (renew_) {
    col_wall_renew_ = ncol_base_;
    col_pair_renew_ = col_wall_renew_ + N_RENEW * nmesh_;
    ncol_ = col_pair_renew_ + N_RENEW * MAXPARTNER;
  }
  if (fresh_) {
    col_quat_ = ncol_base_;
    col_fresh_wall_ = col_quat_ + N_QUAT;
    col_fresh_pair_ = col_fresh_wall_ + fa::STATE_SIZE * nmesh_;
    ncol_ = col_fresh_pair_ + fa::STATE_SIZE * MAXPARTNER;
  }
  wall_quat_.assign(N_QUAT * nmesh_, 0.0);  // zero: the identity (fresh_area_kernel.h)

  wall_charge_base_.assign(nmesh_, 0.0);
  wall_charge_part_.assign(nmesh_, 0.0);

  restart_global = 1;
  restart_peratom = 1;
  create_attribute = 1;
  comm_forward = fresh_ ? 1 + N_QUAT : 1;  // charge (and the orientation quaternion)
  vector_flag = 1;
  size_vector = N_GLOBAL_FIXED + nmesh_;  // + the charge of each mesh
  global_freq = 1;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = N_OUTPUT_COLS;
  peratom_freq = 1;

  grow_arrays(atom->nmax);
  atom->add_callback(0);
  atom->add_callback(1);
  for (int i = 0; i < atom->nlocal; i++) set_arrays(i);
}

/* ---------------------------------------------------------------------- */

FixTribocharge::~FixTribocharge()
{
  atom->delete_callback(id, 0);
  atom->delete_callback(id, 1);
  memory->destroy(state_);
  memory->destroy(flags_);
}

/* ----------------------------------------------------------------------
   read one numeric value of a keyword, with a message naming keyword and unit
------------------------------------------------------------------------- */

double FixTribocharge::parse_double(char **arg, int iarg, int narg, const char *keyword,
                                    const char *unit, bool positive)
{
  char msg[512];
  if (iarg >= narg) {
    std::snprintf(msg, sizeof(msg), "keyword '%s' is missing a value (%s)", keyword, unit);
    error->fix_error(FLERR, this, msg);
  }
  char *end = NULL;
  errno = 0;
  const double value = std::strtod(arg[iarg], &end);
  if (end == arg[iarg] || *end != '\0' || errno == ERANGE || !std::isfinite(value)) {
    std::snprintf(msg, sizeof(msg), "keyword '%s' expects a number (%s), got '%s'", keyword,
                  unit, arg[iarg]);
    error->fix_error(FLERR, this, msg);
  }
  if (positive && !(value > 0.0)) {
    std::snprintf(msg, sizeof(msg), "keyword '%s' must be > 0 (%s), got %s", keyword, unit,
                  arg[iarg]);
    error->fix_error(FLERR, this, msg);
  }
  return value;
}

/* ---------------------------------------------------------------------- */

void FixTribocharge::parse_args(int narg, char **arg)
{
  char msg[512];
  bool have_phi = false, have_asp = false, have_meshes = false, have_phi_mesh = false;
  bool have_e_real = false;
  phi_type_.assign(ntypes_ + 1, 0.0);
  a_sp_.assign(ntypes_ + 1, 0.0);
  e_real_.assign(ntypes_ + 1, 0.0);

  int iarg = 3;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    if (std::strcmp(kw, "k_s") == 0) {
      k_s_ = parse_double(arg, iarg + 1, narg, kw, "C m^-2 V^-1", true);
      iarg += 2;
    } else if (std::strcmp(kw, "gap_wall") == 0) {
      gap_wall_ = parse_double(arg, iarg + 1, narg, kw, "m", true);
      iarg += 2;
    } else if (std::strcmp(kw, "gap_particle") == 0) {
      gap_pair_ = parse_double(arg, iarg + 1, narg, kw, "m", true);
      iarg += 2;
    } else if (std::strcmp(kw, "image_factor") == 0) {
      image_factor_ = parse_double(arg, iarg + 1, narg, kw, "dimensionless", true);
      iarg += 2;
    } else if (std::strcmp(kw, "work_function") == 0 || std::strcmp(kw, "a_sp") == 0 ||
               std::strcmp(kw, "youngs_real") == 0) {
      const bool is_phi = kw[0] == 'w', is_asp = kw[0] == 'a';
      const char *unit = is_phi ? "V" : (is_asp ? "m^2" : "Pa");
      if (iarg + ntypes_ >= narg) {
        std::snprintf(msg, sizeof(msg),
                      "keyword '%s' expects %d values (%s), one per atom type", kw, ntypes_,
                      unit);
        error->fix_error(FLERR, this, msg);
      }
      for (int t = 1; t <= ntypes_; t++) {
        const double v = parse_double(arg, iarg + t, narg, kw, unit, !is_phi);
        if (is_phi) phi_type_[t] = v;
        else if (is_asp) a_sp_[t] = v;
        else e_real_[t] = v;
      }
      if (is_phi) have_phi = true;
      else if (is_asp) have_asp = true;
      else have_e_real = true;
      iarg += 1 + ntypes_;
    } else if (std::strcmp(kw, "n_meshes") == 0) {
      const double v = parse_double(arg, iarg + 1, narg, kw, "count", false);
      if (v < 0 || v != std::floor(v))
        error->fix_error(FLERR, this, "keyword 'n_meshes' expects a whole number >= 0");
      nmesh_ = static_cast<int>(v);
      if (nmesh_ > MAXMESH) {
        std::snprintf(msg, sizeof(msg), "keyword 'n_meshes' allows at most %d meshes, got %d",
                      MAXMESH, nmesh_);
        error->fix_error(FLERR, this, msg);
      }
      iarg += 2;
    } else if (std::strcmp(kw, "meshes") == 0) {
      if (iarg + nmesh_ >= narg || nmesh_ == 0)
        error->fix_error(FLERR, this,
                         "keyword 'meshes' expects the IDs of 'n_meshes' fix mesh/surface; "
                         "give 'n_meshes N' first");
      mesh_ids_.clear();
      for (int m = 0; m < nmesh_; m++) mesh_ids_.push_back(arg[iarg + 1 + m]);
      have_meshes = true;
      iarg += 1 + nmesh_;
    } else if (std::strcmp(kw, "wall_work_function") == 0) {
      if (iarg + nmesh_ >= narg || nmesh_ == 0)
        error->fix_error(FLERR, this,
                         "keyword 'wall_work_function' expects one value (V) per mesh; "
                         "give 'n_meshes N' first");
      phi_mesh_.clear();
      for (int m = 0; m < nmesh_; m++)
        phi_mesh_.push_back(parse_double(arg, iarg + 1 + m, narg, kw, "V", false));
      have_phi_mesh = true;
      iarg += 1 + nmesh_;
    } else if (std::strcmp(kw, "stiffness_correction") == 0) {
      if (iarg + 1 >= narg)
        error->fix_error(FLERR, this,
                         "keyword 'stiffness_correction' expects 'none', 'impact', "
                         "'quasistatic' or 'hybrid'");
      const char *v = arg[iarg + 1];
      if (std::strcmp(v, "none") == 0) stiffness_mode_ = STIFF_NONE;
      else if (std::strcmp(v, "impact") == 0) stiffness_mode_ = STIFF_IMPACT;
      else if (std::strcmp(v, "quasistatic") == 0) stiffness_mode_ = STIFF_QUASISTATIC;
      else if (std::strcmp(v, "hybrid") == 0) stiffness_mode_ = STIFF_HYBRID;
      else {
        std::snprintf(msg, sizeof(msg),
                      "keyword 'stiffness_correction' expects 'none', 'impact', "
                      "'quasistatic' or 'hybrid', got '%s'", v);
        error->fix_error(FLERR, this, msg);
      }
      iarg += 2;
    } else if (std::strcmp(kw, "initial_charge") == 0) {
      if (iarg + 1 >= narg || std::strncmp(arg[iarg + 1], "v_", 2) != 0)
        error->fix_error(FLERR, this,
                         "keyword 'initial_charge' expects v_NAME, an atom-style variable of "
                         "initial charges (C)");
      init_charge_name_ = arg[iarg + 1] + 2;
      init_charge_pending_ = true;
      iarg += 2;
    } else if (std::strcmp(kw, "rolling_renewal") == 0) {
      renew_factor_ = parse_double(arg, iarg + 1, narg, kw, "dimensionless renewal factor F",
                                   false);
      if (renew_factor_ < 0.0) {
        std::snprintf(msg, sizeof(msg),
                      "keyword 'rolling_renewal' must be >= 0 (0: off), got %s", arg[iarg + 1]);
        error->fix_error(FLERR, this, msg);
      }
      iarg += 2;
    } else if (std::strcmp(kw, "law") == 0) {
      const char *v = iarg + 1 < narg ? arg[iarg + 1] : "";
      if (std::strcmp(v, "collision") == 0) fresh_ = false;
      else if (std::strcmp(v, "fresh_area") == 0) fresh_ = true;
      else {
        std::snprintf(msg, sizeof(msg),
                      "keyword 'law' expects 'collision' or 'fresh_area', got '%s'", v);
        error->fix_error(FLERR, this, msg);
      }
      iarg += 2;
    } else if (std::strcmp(kw, "gain_cap") == 0) {
      if (iarg + 1 < narg && std::strcmp(arg[iarg + 1], "none") == 0) gain_cap_ = 0.0;
      else gain_cap_ = parse_double(arg, iarg + 1, narg, kw, "dimensionless, or 'none'", true);
      iarg += 2;
    } else {
      std::snprintf(msg, sizeof(msg),
                    "unknown keyword '%s' (allowed: k_s work_function a_sp gap_wall "
                    "gap_particle image_factor n_meshes meshes wall_work_function "
                    "stiffness_correction youngs_real gain_cap initial_charge rolling_renewal law)",
                    kw);
      error->fix_error(FLERR, this, msg);
    }
  }

  if (k_s_ <= 0.0) error->fix_error(FLERR, this, "keyword 'k_s' (C m^-2 V^-1) is required");
  if (!have_phi)
    error->fix_error(FLERR, this,
                     "keyword 'work_function' (V, one value per atom type) is required");
  if (!have_asp)
    error->fix_error(FLERR, this, "keyword 'a_sp' (m^2, one value per atom type) is required");
  if (nmesh_ > 0 && !have_meshes)
    error->fix_error(FLERR, this, "'n_meshes' > 0 needs 'meshes ID ...'");
  if (nmesh_ > 0 && !have_phi_mesh)
    error->fix_error(FLERR, this,
                     "'n_meshes' > 0 needs 'wall_work_function' (V, one value per mesh)");
  if (stiffness_mode_ != STIFF_NONE && !have_e_real)
    error->fix_error(FLERR, this,
                     "'stiffness_correction impact|quasistatic|hybrid' needs 'youngs_real' (Pa, one "
                     "value per atom type)");
  if (fresh_ && renew_factor_ > 0.0)
    error->fix_error(FLERR, this,
                     "'law fresh_area' counts rolling itself; drop 'rolling_renewal' (or use "
                     "'law collision')");
  if (stiffness_mode_ == STIFF_NONE && have_e_real)
    error->fix_error(FLERR, this,
                     "'youngs_real' is given but 'stiffness_correction' is 'none'; add "
                     "'stiffness_correction impact' or 'quasistatic'");
}

/* ---------------------------------------------------------------------- */

int FixTribocharge::setmask()
{
  int mask = 0;
  mask |= FixConst::POST_FORCE;
  return mask;
}

/* ---------------------------------------------------------------------- */

double FixTribocharge::estar_sim(int ti, int tj)
{
  const int n = ntypes_;
  FixPropertyGlobal *ym = static_cast<FixPropertyGlobal *>(
    modify->find_fix_property("youngsModulus", "property/global", "peratomtype", n, 0, style));
  FixPropertyGlobal *pr = static_cast<FixPropertyGlobal *>(
    modify->find_fix_property("poissonsRatio", "property/global", "peratomtype", n, 0, style));
  const double *y = ym->get_values(), *nu = pr->get_values();
  return tk::effective_modulus(y[ti - 1], nu[ti - 1], y[tj - 1], nu[tj - 1]);
}

/* ---------------------------------------------------------------------- */

void FixTribocharge::init()
{
  char msg[512];
  if (force->newton_pair)
    error->fix_error(FLERR, this, "requires 'newton off' (each rank updates its own spheres)");
  if (force->pair == NULL || force->pair_match("gran", 0) == NULL)
    error->fix_error(FLERR, this, "requires a granular pair style (pair_style gran ...)");
  if (atom->map_style == 0)
    error->fix_error(FLERR, this, "requires 'atom_modify map array' (partners are found by tag)");
  if (atom->ntypes != ntypes_)
    error->fix_error(FLERR, this, "number of atom types changed since the fix was defined");
  if (fresh_ && !atom->omega_flag)
    error->fix_error(FLERR, this, "'law fresh_area' needs per-atom omega (atom_style granular)");
  if (renew_ && !atom->omega_flag)
    error->fix_error(FLERR, this, "'rolling_renewal' needs per-atom omega (atom_style granular)");
  if (renew_ && !comm->ghost_velocity)
    error->fix_error(FLERR, this,
                     "'rolling_renewal' needs the angular velocity of ghost spheres; add "
                     "'communicate single vel yes' before the fix");

  // exactly one fix multisphere, if any: it gives the body of local and ghost atoms
  fix_ms_ = NULL;
  for (int ifix = 0; ifix < modify->nfix; ifix++)
    if (std::strncmp(modify->fix[ifix]->style, "multisphere", 11) == 0) {
      if (fix_ms_)
        error->fix_error(FLERR, this, "found more than one fix multisphere; use exactly one");
      fix_ms_ = static_cast<FixMultisphere *>(modify->fix[ifix]);
    }

  // wall meshes: must be fix mesh/surface, and fix wall/gran must run before this fix
  meshes_.assign(nmesh_, NULL);
  const int me_index = modify->find_fix(id);
  for (int m = 0; m < nmesh_; m++) {
    const int ifix = modify->find_fix(mesh_ids_[m].c_str());
    if (ifix < 0) {
      std::snprintf(msg, sizeof(msg), "mesh '%s' in 'meshes' is not a defined fix",
                    mesh_ids_[m].c_str());
      error->fix_error(FLERR, this, msg);
    }
    if (std::strncmp(modify->fix[ifix]->style, "mesh/surface", 12) != 0) {
      std::snprintf(msg, sizeof(msg), "fix '%s' in 'meshes' is a '%s', not a fix mesh/surface",
                    mesh_ids_[m].c_str(), modify->fix[ifix]->style);
      error->fix_error(FLERR, this, msg);
    }
    meshes_[m] = static_cast<FixMeshSurface *>(modify->fix[ifix]);
    if (!meshes_[m]->hasNeighList()) {
      std::snprintf(msg, sizeof(msg),
                    "mesh '%s' is not used by any fix wall/gran; define 'fix wall/gran ... "
                    "meshes %s' before this fix", mesh_ids_[m].c_str(), mesh_ids_[m].c_str());
      error->fix_error(FLERR, this, msg);
    }
  }
  if (renew_ && comm->me == 0)
    for (int m = 0; m < nmesh_; m++) {
      if (!tribodem::has_surface_ang_vel(meshes_[m])) continue;
      const double *a = tribodem::surface_axis(meshes_[m]);
      const char *var = tribodem::surface_omega_variable(meshes_[m]);
      char rate[256];
      if (var) std::snprintf(rate, sizeof(rate), "v_%s", var);
      else std::snprintf(rate, sizeof(rate), "%g", tribodem::surface_omega(meshes_[m]));
      std::snprintf(msg, sizeof(msg),
                    "fix tribocharge: mesh '%s' has surface_ang_vel (axis %g %g %g, omega %s "
                    "rad/s): rolling renewal counts its wall contacts with omega - Omega_wall",
                    mesh_ids_[m].c_str(), a[0], a[1], a[2], rate);
      error->message(FLERR, msg);
    }
  int last_wall = -1;
  for (int ifix = 0; ifix < modify->nfix; ifix++)
    if (std::strncmp(modify->fix[ifix]->style, "wall/gran", 9) == 0) last_wall = ifix;
  if (nmesh_ > 0 && last_wall > me_index)
    error->fix_error(FLERR, this,
                     "must be defined after every fix wall/gran (it reads their contacts of "
                     "the same step)");
  for (int m = 0; m < nmesh_; m++)
    if (meshes_[m]->contactHistory() == NULL && !warned_no_history_ && comm->me == 0) {
      error->warning(FLERR, "fix tribocharge: a wall mesh has no contact history (fix "
                            "wall/gran without 'tangential history'); falling back to a loop "
                            "over all mesh triangles, which is slower");
      warned_no_history_ = true;
    }

  // contact-area correction for reduced stiffness (docs/model.md)
  const int n1 = ntypes_ + 1;
  pair_factor_.assign(n1 * n1, 1.0);
  uniform_pair_factor_ = 1.0;
  wall_factor_.assign(nmesh_ * n1, 1.0);
  hybrid_ = stiffness_mode_ == STIFF_HYBRID;
  // law fresh_area: S with the impact factor, a^2 with the quasi-static one, whatever the
  // mode (none: the simulated modulus is the real one, both factors 1)
  const bool both = hybrid_ || fresh_;
  if (fresh_) {
    pair_fimp_.assign(n1 * n1, 1.0);
    pair_fqs_.assign(n1 * n1, 1.0);
    wall_fimp_.assign(nmesh_ * n1, 1.0);
    wall_fqs_.assign(nmesh_ * n1, 1.0);
  }
  if (stiffness_mode_ != STIFF_NONE) {
    FixPropertyGlobal *pr = static_cast<FixPropertyGlobal *>(modify->find_fix_property(
      "poissonsRatio", "property/global", "peratomtype", ntypes_, 0, style));
    const double *nu = pr->get_values();
    // one table per exponent: hybrid needs both, the other modes one (in pair_factor_)
    for (int pass = 0; pass < (both ? 2 : 1); pass++) {
      const bool impact = both ? pass == 0 : stiffness_mode_ == STIFF_IMPACT;
      const double p = impact ? tk::AREA_EXPONENT_IMPACT : tk::AREA_EXPONENT_QUASISTATIC;
      std::vector<double> pf(n1 * n1, 1.0), wf(nmesh_ * n1, 1.0);
      for (int ti = 1; ti <= ntypes_; ti++)
        for (int tj = ti; tj <= ntypes_; tj++) {
          const double real = tk::effective_modulus(e_real_[ti], nu[ti - 1], e_real_[tj],
                                                    nu[tj - 1]);
          const double f = tk::area_correction(real, estar_sim(ti, tj), p);
          pf[ti * n1 + tj] = f;
          pf[tj * n1 + ti] = f;
        }
      for (int m = 0; m < nmesh_; m++) {
        const int tw = meshes_[m]->atomTypeWall();
        for (int t = 1; t <= ntypes_; t++) wf[m * n1 + t] = pf[t * n1 + tw];
      }
      if (!both) {
        pair_factor_ = pf;
        wall_factor_ = wf;
      } else if (impact) {
        pair_fimp_ = pf;
        wall_fimp_ = wf;
      } else {
        pair_fqs_ = pf;
        wall_fqs_ = wf;
      }
    }
    uniform_pair_factor_ = pair_factor_[1 * n1 + 1];
    for (int ti = 1; ti <= ntypes_; ti++)
      for (int tj = 1; tj <= ntypes_; tj++)
        if (pair_factor_[ti * n1 + tj] != uniform_pair_factor_) uniform_pair_factor_ = -1.0;
  }
  reduced_valid_ = false;
}

/* ---------------------------------------------------------------------- */

void FixTribocharge::setup(int)
{
  if (init_charge_pending_) {
    // initial charges [C], once, from an atom-style variable (not after a restart)
    std::vector<char> name(init_charge_name_.begin(), init_charge_name_.end());
    name.push_back('\0');
    const int ivar = input->variable->find(&name[0]);
    if (ivar < 0 || !input->variable->atomstyle(ivar)) {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "'initial_charge v_%s': no atom-style variable '%s'; define e.g. "
                    "'variable %s atom (id==1)*1e-13'", init_charge_name_.c_str(),
                    init_charge_name_.c_str(), init_charge_name_.c_str());
      error->fix_error(FLERR, this, msg);
    }
    std::vector<double> q0(atom->nlocal > 0 ? atom->nlocal : 1, 0.0);
    input->variable->compute_atom(ivar, igroup, &q0[0], 1, 0);
    for (int i = 0; i < atom->nlocal; i++)
      if (atom->mask[i] & groupbit) state_[i][COL_Q] = q0[i];
    init_charge_pending_ = false;
  }
  comm->forward_comm_fix(this);
  reduced_valid_ = false;
}

/* ----------------------------------------------------------------------
   the one hook: runs after pair and wall forces of this step, so the wall
   contact histories hold exactly the triangles touched now
------------------------------------------------------------------------- */

void FixTribocharge::post_force(int)
{
  if (fresh_) {
    update_wall_spin();
    integrate_orientations();  // then sent to the ghosts with the charges
  }
  comm->forward_comm_fix(this);  // ghost charges as of the start of this step
  transfers_.clear();

  if (fresh_) {
    pair_contacts_fresh();
    end_fresh_pairs();
    for (int m = 0; m < nmesh_; m++) wall_contacts<false, true>(m);
  } else if (renew_) {
    update_wall_spin();
    pair_contacts<true>();
    end_pair_collisions();
    for (int m = 0; m < nmesh_; m++) wall_contacts<true, false>(m);
  } else {
    pair_contacts<false>();
    end_pair_collisions();
    for (int m = 0; m < nmesh_; m++) wall_contacts<false, false>(m);
  }

  // every transfer of this step used the charges of its start; apply them now
  for (size_t k = 0; k < transfers_.size(); k++)
    state_[transfers_[k].first][COL_Q] += transfers_[k].second;
  reduced_valid_ = false;
}

/* ----------------------------------------------------------------------
   Omega_wall of every mesh [rad/s] (rolling renewal): the surface angular velocity
   W a/|a| of a mesh with `surface_ang_vel` as of this step (FixMeshSurface
   re-evaluates a variable W in pre_force), else 0
------------------------------------------------------------------------- */

void FixTribocharge::update_wall_spin()
{
  wall_spin_.assign(3 * nmesh_, 0.0);
  for (int m = 0; m < nmesh_; m++)
    tribodem::surface_angular_velocity(meshes_[m], &wall_spin_[3 * m]);
}

/* ----------------------------------------------------------------------
   an error found by this rank alone (per-atom or per-contact code, where other
   ranks may not take the same branch): Error::one aborts the whole job without a
   collective call.  It prints only on a rank with a screen (rank 0), so the
   message goes to stderr on the others.
------------------------------------------------------------------------- */

void FixTribocharge::error_one(const char *file, int line, const char *msg)
{
  char text[768];
  std::snprintf(text, sizeof(text), "Fix %s (id %s): %s", style, id, msg);
  if (screen == NULL) {
    std::fprintf(stderr, "ERROR on proc %d: %s (%s:%d)\n", comm->me, text, file, line);
    std::fflush(stderr);
  }
  error->one(file, line, text);
}

/* ---------------------------------------------------------------------- */

void FixTribocharge::tally_gain(double g, bool count_overshoot)
{
  if (g > gmax_part_) gmax_part_ = g;
  if (count_overshoot && g > 1.0) n_over_part_ += 1.0;
}

/* ---------------------------------------------------------------------- */

__attribute__((always_inline)) inline void FixTribocharge::record_partner(int i, double tag_j, double area)
{
  double *row = state_[i];
  const int np = flags_[i][0] & 0xff;
  double *slot = row + col_partner_;
  for (int k = 0; k < np; k++, slot += 2)
    if (slot[0] == tag_j) {
      if (area > slot[1]) slot[1] = area;
      flags_[i][1] |= 1 << k;
      return;
    }
  if (np >= MAXPARTNER) {
    char msg[256];
    std::snprintf(msg, sizeof(msg), "atom %d touches more than %d spheres at once",
                  atom->tag[i], MAXPARTNER);
    error_one(FLERR, msg);
  }
  slot[0] = tag_j;
  slot[1] = area;
  flags_[i][1] |= 1 << np;
  row[col_npartner_] = np + 1;
  flags_[i][0] = (flags_[i][0] & ~0xff) | (np + 1);
}

/* ----------------------------------------------------------------------
   record_partner for the renewal path: returns the slot index, is_new = created now
------------------------------------------------------------------------- */

int FixTribocharge::record_partner_slot(int i, double tag_j, double area, bool &is_new)
{
  double *row = state_[i];
  const int np = flags_[i][0] & 0xff;
  double *slot = row + col_partner_;
  for (int k = 0; k < np; k++, slot += 2)
    if (slot[0] == tag_j) {
      if (area > slot[1]) slot[1] = area;
      flags_[i][1] |= 1 << k;
      is_new = false;
      return k;
    }
  record_partner(i, tag_j, area);
  is_new = true;
  return np;
}

/* ----------------------------------------------------------------------
   rolling renewal of the running collision of local sphere s with sphere
   `other` (local or ghost): n is the unit normal from sphere lo to sphere hi
   (lo, hi = s and other ordered by tag), NULL if undefined (coincident centres:
   only S_m is updated); after the area update of this step
------------------------------------------------------------------------- */

void FixTribocharge::renew_partner(int s, int other, double tag_other, double area,
                                   const double *n, int lo, int hi)
{
  bool is_new = false;
  const int k = record_partner_slot(s, tag_other, area, is_new);
  if (n == NULL) return;  // no normal this step: L and the stored normal are left alone
  double *row = state_[s];
  double *rs = row + col_pair_renew_ + N_RENEW * k;
  if (is_new || (rs[1] == 0.0 && rs[2] == 0.0 && rs[3] == 0.0)) {
    // first step of the contact (or a state restarted without renewal): only store n
    rs[0] = 0.0;
    rs[1] = n[0];
    rs[2] = n[1];
    rs[3] = n[2];
    return;
  }
  const double mark = touched_renewal(rs) ? 2.0 : 1.0;  // hybrid: flag in |n|
  const double dn[3] = {n[0] - rs[1] / mark, n[1] - rs[2] / mark, n[2] - rs[3] / mark};
  double **omega = atom->omega;
  double *radius = atom->radius;
  const double dt = update->dt;
  const double t_lo = tk::surface_travel(radius[lo], dn, dt, omega[lo], n);
  const double t_hi = tk::surface_travel(radius[hi], dn, dt, omega[hi], n);
  rs[0] += std::max(t_lo, t_hi);
  rs[1] = mark * n[0];
  rs[2] = mark * n[1];
  rs[3] = mark * n[2];
  const int ts = atom->type[s], to = atom->type[other];
  // hybrid: the enduring contact's length uses the quasi-static-corrected area
  const double f_qs = hybrid_ ? pair_fqs_[ts * (ntypes_ + 1) + to] : 1.0;
  if (rs[0] < tk::renewal_length(renew_factor_, area * f_qs)) return;

  // renewal: transfer as at a separation with the S_m so far, then restart S_m and L
  double *slot = row + col_partner_ + 2 * k;
  const double s_m = slot[1] * f_qs;  // hybrid: a segment ending at a renewal is quasi-static
  const double g = tk::pair_gain(k_s_, s_m, gap_pair_, a_sp_[ts], a_sp_[to]);
  const double dq = tk::pair_transfer(row[COL_Q], a_sp_[ts], phi_type_[ts], state_[other][COL_Q],
                                      a_sp_[to], phi_type_[to], s_m, k_s_, gap_pair_) *
                    tk::gain_cap_scale(g, gain_cap_);
  transfers_.push_back(std::make_pair(s, dq));
  row[COL_NPAIR] += 1.0;
  n_pair_part_ += 1.0;
  n_pair_renew_part_ += 1.0;
  tally_gain(g, atom->tag[s] < static_cast<int>(tag_other));  // count each pair once
  slot[1] = area;
  rs[0] = 0.0;
  if (hybrid_ && mark == 1.0)
    for (int d = 1; d <= 3; d++) rs[d] = 2.0 * rs[d];  // the contact has now renewed
}

/* ----------------------------------------------------------------------
   flags_ entry of atom i rebuilt from its state row
------------------------------------------------------------------------- */

int FixTribocharge::flags_from_row(int i) const
{
  int f = static_cast<int>(state_[i][col_npartner_]) & 0xff;
  for (int m = 0; m < nmesh_; m++)
    if (state_[i][col_wall_area_ + m] > 0.0) f |= 1 << (8 + m);
  return f;
}

/* ----------------------------------------------------------------------
   sphere-sphere contacts between different bodies, from pair gran's list
------------------------------------------------------------------------- */

template <bool RENEW>
void FixTribocharge::pair_contacts()
{
  const int nlocal = atom->nlocal;
  const bool all = igroup == 0;  // group all: skip the mask look-ups
  for (int i = 0; i < nlocal; i++) flags_[i][1] = 0;

  NeighList *list = force->pair->list;
  if (list == NULL) return;
  double **x = atom->x;
  double *radius = atom->radius;
  int *type = atom->type;
  int *mask = atom->mask;
  int *tag = atom->tag;
  const int n1 = ntypes_ + 1;

  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    if (!all && !(mask[i] & groupbit)) continue;
    const int *jlist = list->firstneigh[i];
    const int jnum = list->numneigh[i];
    const int body_i = fix_ms_ ? fix_ms_->belongs_to(i) : -1;
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      if (!all && !(mask[j] & groupbit)) continue;
      const double dx = x[i][0] - x[j][0];
      const double dy = x[i][1] - x[j][1];
      const double dz = x[i][2] - x[j][2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double radsum = radius[i] + radius[j];
      if (rsq >= radsum * radsum) continue;
      // primary spheres of one body never exchange charge
      if (fix_ms_ && body_i >= 0 && fix_ms_->belongs_to(j) == body_i) continue;
      const double overlap = radsum - std::sqrt(rsq);
      const double factor = uniform_pair_factor_ > 0.0 ? uniform_pair_factor_
                                                       : pair_factor_[type[i] * n1 + type[j]];
      const double area =
        tk::hertz_area(tk::effective_radius(radius[i], radius[j]), overlap) * factor;
      if (!RENEW) {
        if (i < nlocal) record_partner(i, static_cast<double>(tag[j]), area);
        if (j < nlocal) record_partner(j, static_cast<double>(tag[i]), area);
      } else {
        // one orientation on every rank: from the lower to the higher tag (bit-identical
        // normals, so both owners of a pair take the same renewal decisions)
        const int lo = tag[i] < tag[j] ? i : j, hi = tag[i] < tag[j] ? j : i;
        const double dist = std::sqrt(rsq);
        // coincident centres define no normal: the pair makes no rolling update this step
        const double n[3] = {(x[hi][0] - x[lo][0]) / dist, (x[hi][1] - x[lo][1]) / dist,
                             (x[hi][2] - x[lo][2]) / dist};
        const double *nv = dist > 0.0 ? n : NULL;
        if (i < nlocal) renew_partner(i, j, static_cast<double>(tag[j]), area, nv, lo, hi);
        if (j < nlocal) renew_partner(j, i, static_cast<double>(tag[i]), area, nv, lo, hi);
      }
    }
  }
}

/* ----------------------------------------------------------------------
   collisions not seen this step have separated: transfer once
------------------------------------------------------------------------- */

void FixTribocharge::end_pair_collisions()
{
  const int nlocal = atom->nlocal;
  int *type = atom->type;
  int *tag = atom->tag;
  for (int i = 0; i < nlocal; i++) {
    int np = flags_[i][0] & 0xff;
    if (np == 0) continue;
    unsigned int seen = static_cast<unsigned int>(flags_[i][1]);
    if (seen == (1u << np) - 1u) continue;  // all still in contact
    double *row = state_[i];
    for (int k = np - 1; k >= 0; k--) {
      if ((seen >> k) & 1u) continue;  // still in contact
      double *slot = row + col_partner_ + 2 * k;
      const double tag_j = slot[0];
      double area = slot[1];
      const int j = atom->map(static_cast<int>(tag_j));
      if (j >= 0) {
        const int ti = type[i], tj = type[j];
        if (hybrid_) {
          // plain collision: impact factor; a segment after a renewal: quasi-static
          const bool renewed = renew_ && touched_renewal(row + col_pair_renew_ + N_RENEW * k);
          area *= (renewed ? pair_fqs_ : pair_fimp_)[ti * (ntypes_ + 1) + tj];
        }
        const double g = tk::pair_gain(k_s_, area, gap_pair_, a_sp_[ti], a_sp_[tj]);
        const double dq = tk::pair_transfer(row[COL_Q], a_sp_[ti], phi_type_[ti],
                                            state_[j][COL_Q], a_sp_[tj], phi_type_[tj], area,
                                            k_s_, gap_pair_) *
                          tk::gain_cap_scale(g, gain_cap_);
        transfers_.push_back(std::make_pair(i, dq));
        row[COL_NPAIR] += 1.0;
        n_pair_part_ += 1.0;
        tally_gain(g, tag[i] < static_cast<int>(tag_j));  // count each pair once
      } else {
        n_lost_part_ += 1.0;  // partner deleted or out of reach: no transfer
      }
      // remove slot k: move the last slot (already examined) into it
      double *last = row + col_partner_ + 2 * (np - 1);
      slot[0] = last[0];
      slot[1] = last[1];
      last[0] = last[1] = 0.0;
      if (renew_) {
        double *rs = row + col_pair_renew_ + N_RENEW * k;
        double *rl = row + col_pair_renew_ + N_RENEW * (np - 1);
        for (int c = 0; c < N_RENEW; c++) {
          rs[c] = rl[c];
          rl[c] = 0.0;
        }
      }
      if ((seen >> (np - 1)) & 1u) seen |= 1u << k;
      else seen &= ~(1u << k);
      seen &= ~(1u << (np - 1));
      np--;
    }
    row[col_npartner_] = np;
    flags_[i][0] = (flags_[i][0] & ~0xff) | np;
  }
}

/* ----------------------------------------------------------------------
   one sphere-wall transfer of local sphere i with mesh m and area S_m [m^2]
   (at a separation, or at a rolling renewal); updates the counters
------------------------------------------------------------------------- */

__attribute__((always_inline)) inline void FixTribocharge::wall_transfer_now(int i, int m,
                                                                             double area)
{
  double *row = state_[i];
  const int ti = atom->type[i];
  const double g = tk::wall_gain(k_s_, area, gap_wall_, image_factor_, a_sp_[ti]);
  const double dq = tk::wall_transfer(row[COL_Q], a_sp_[ti], area, k_s_,
                                      phi_mesh_[m] - phi_type_[ti], gap_wall_, image_factor_) *
                    tk::gain_cap_scale(g, gain_cap_);
  transfers_.push_back(std::make_pair(i, dq));
  wall_charge_part_[m] -= dq;
  row[COL_NWALL] += 1.0;
  row[COL_LAST_AREA] = area;
  row[COL_LAST_OVERLAP] = row[col_wall_overlap_ + m];
  n_wall_part_ += 1.0;
  tally_gain(g, true);
}

/* ----------------------------------------------------------------------
   sphere-wall collisions with mesh m: one collision state per sphere and
   mesh, largest area over touched facets and over time.  RENEW: also the
   rolled length, with the overlap-weighted mean of the unit vectors from the
   sphere centre to the closest points of the touched facets as the normal
------------------------------------------------------------------------- */

template <bool RENEW, bool FRESH>
void FixTribocharge::wall_contacts(int m)
{
  const int nlocal = atom->nlocal;
  double **x = atom->x;
  double *radius = atom->radius;
  int *type = atom->type;
  int *mask = atom->mask;
  TriMesh *mesh = meshes_[m]->triMesh();
  FixContactHistoryMesh *hist = meshes_[m]->contactHistory();
  const int n1 = ntypes_ + 1;
  double delta[3], bary[3];
  int barysign = 0;

  if (hist == NULL) {
    // no contact history: visit every triangle's neighbour atoms
    wall_overlap_.assign(nlocal, 0.0);
    if (RENEW || FRESH) wall_normal_.assign(4 * nlocal, 0.0);
    FixNeighlistMesh *nl = meshes_[m]->meshNeighlist();
    const int ntri = mesh->sizeLocal() + mesh->sizeGhost();
    for (int itri = 0; itri < ntri; itri++) {
      const std::vector<int> &cl = nl->get_contact_list(itri);
      for (size_t c = 0; c < cl.size(); c++) {
        const int i = cl[c];
        if (i >= nlocal || !(mask[i] & groupbit)) continue;
        const double dn = mesh->resolveTriSphereContactBary(i, itri, radius[i], x[i], delta,
                                                             bary, barysign, true);
        if (dn < 0.0 && -dn > wall_overlap_[i]) wall_overlap_[i] = -dn;
        if ((RENEW || FRESH) && dn < 0.0) {
          const double w = -dn / std::sqrt(delta[0] * delta[0] + delta[1] * delta[1] +
                                           delta[2] * delta[2]);
          for (int d = 0; d < 3; d++) wall_normal_[4 * i + d] += w * delta[d];
          wall_normal_[4 * i + 3] += -dn;  // the sum of the weights (overlaps) [m]
        }
      }
    }
  }

  const int bit = 1 << (8 + m);
  const bool all = igroup == 0;
  if (hist) {
    // triangle id -> local index, rebuilt every step (a moving or parallel mesh re-indexes);
    // O(triangles), much cheaper than TrackingMesh::map's tree look-up per contact
    const int ntri = mesh->sizeLocal() + mesh->sizeGhost();
    std::fill(tri_index_.begin(), tri_index_.end(), -1);
    for (int itri = 0; itri < ntri; itri++) {
      const int id = mesh->id(itri);
      if (id >= static_cast<int>(tri_index_.size())) tri_index_.resize(id + 1, -1);
      if (id >= 0 && tri_index_[id] < 0) tri_index_[id] = itri;
    }
  }
  const int ntri_ids = static_cast<int>(tri_index_.size());

  for (int i = 0; i < nlocal; i++) {
    double overlap = 0.0;
    double nsum[3] = {0.0, 0.0, 0.0};
    double wsum = 0.0;  // sum of the overlaps of the touched facets [m] (renewal)
    if (hist) {
      if (hist->n_partner(i) == 0 && !(flags_[i][0] & bit)) continue;  // the common case
      if (!all && !(mask[i] & groupbit)) continue;
      // only the triangles this sphere already touches (fix wall/gran ran before us)
      const int npart = hist->n_partner(i);
      if (npart > 0) {
        const int nn = hist->nneighs(i);
        for (int k = 0, found = 0; k < nn && found < npart; k++) {
          const int id_tri = hist->partner(i, k);
          if (id_tri < 0) continue;
          found++;
          const int itri = id_tri < ntri_ids ? tri_index_[id_tri] : -1;
          if (itri < 0) continue;
          const double dn = mesh->resolveTriSphereContactBary(i, itri, radius[i], x[i], delta,
                                                               bary, barysign, true);
          if (dn < 0.0 && -dn > overlap) overlap = -dn;
          if ((RENEW || FRESH) && dn < 0.0) {
            const double w = -dn / std::sqrt(delta[0] * delta[0] + delta[1] * delta[1] +
                                             delta[2] * delta[2]);
            for (int d = 0; d < 3; d++) nsum[d] += w * delta[d];
            wsum += -dn;
          }
        }
      }
    } else {
      if (!all && !(mask[i] & groupbit)) continue;
      overlap = wall_overlap_[i];
      if (RENEW || FRESH) {
        for (int d = 0; d < 3; d++) nsum[d] = wall_normal_[4 * i + d];
        wsum = wall_normal_[4 * i + 3];
      }
    }

    if (FRESH) {
      fresh_wall(i, m, overlap, nsum, wsum);
      continue;
    }
    double *row = state_[i];
    if (overlap > 0.0) {
      flags_[i][0] |= bit;
      const double area = tk::hertz_area(radius[i], overlap) * wall_factor_[m * n1 + type[i]];
      if (area > row[col_wall_area_ + m]) row[col_wall_area_ + m] = area;
      if (overlap > row[col_wall_overlap_ + m]) row[col_wall_overlap_ + m] = overlap;
      const double len = RENEW ? std::sqrt(nsum[0] * nsum[0] + nsum[1] * nsum[1] +
                                           nsum[2] * nsum[2])
                               : 0.0;
      // an undefined mean normal (opposite facets cancel, NORMAL_CANCEL): no rolling update
      if (RENEW && len > NORMAL_CANCEL * wsum && std::isfinite(len)) {
        double *rs = row + col_wall_renew_ + N_RENEW * m;
        const double n[3] = {nsum[0] / len, nsum[1] / len, nsum[2] / len};
        const double mark = touched_renewal(rs) ? 2.0 : 1.0;  // hybrid: flag in |n|
        if (rs[1] == 0.0 && rs[2] == 0.0 && rs[3] == 0.0) {
          rs[0] = 0.0;  // first step of the contact: only store n
        } else {
          const double dn[3] = {n[0] - rs[1] / mark, n[1] - rs[2] / mark, n[2] - rs[3] / mark};
          // spin relative to the wall's surface rotation (the surface-wall rule; 0 for most meshes)
          const double *wi = atom->omega[i], *ws = &wall_spin_[3 * m];
          const double rel[3] = {wi[0] - ws[0], wi[1] - ws[1], wi[2] - ws[2]};
          rs[0] += tk::surface_travel(radius[i], dn, update->dt, rel, n);
        }
        rs[1] = mark * n[0];
        rs[2] = mark * n[1];
        rs[3] = mark * n[2];
        // hybrid: the enduring contact's length and transfer use the quasi-static factor
        const double f_qs = hybrid_ ? wall_fqs_[m * n1 + type[i]] : 1.0;
        if (rs[0] >= tk::renewal_length(renew_factor_, area * f_qs) && rs[0] > 0.0) {
          wall_transfer_now(i, m, row[col_wall_area_ + m] * f_qs);
          n_wall_renew_part_ += 1.0;
          row[col_wall_area_ + m] = area;
          row[col_wall_overlap_ + m] = overlap;
          rs[0] = 0.0;
          if (hybrid_ && mark == 1.0)
            for (int d = 1; d <= 3; d++) rs[d] = 2.0 * rs[d];  // the contact has now renewed
        }
      }
    } else if (row[col_wall_area_ + m] > 0.0) {
      double s_m = row[col_wall_area_ + m];
      if (hybrid_) {
        // plain collision: impact factor; a segment after a renewal: quasi-static
        const bool renewed = RENEW && touched_renewal(row + col_wall_renew_ + N_RENEW * m);
        s_m *= (renewed ? wall_fqs_ : wall_fimp_)[m * n1 + type[i]];
      }
      wall_transfer_now(i, m, s_m);
      row[col_wall_area_ + m] = 0.0;
      row[col_wall_overlap_ + m] = 0.0;
      flags_[i][0] &= ~bit;
      if (RENEW) {
        double *rs = row + col_wall_renew_ + N_RENEW * m;
        rs[0] = rs[1] = rs[2] = rs[3] = 0.0;
      }
    }
  }
}

/* ----------------------------------------------------------------------
   law fresh_area: the orientation quaternion of every local sphere and the
   co-rotating frame of every mesh, q <- normalize(q + dt/2 (0, omega) q), with
   the sphere's omega of this step (the half-step value after the initial
   integration) and the mesh's Omega_wall (0 but for `surface_ang_vel`)
------------------------------------------------------------------------- */

void FixTribocharge::integrate_orientations()
{
  const double dt = update->dt;
  double **omega = atom->omega;
  for (int i = 0; i < atom->nlocal; i++) fa::quat_integrate(state_[i] + col_quat_, omega[i], dt);
  for (int m = 0; m < nmesh_; m++)
    fa::quat_integrate(&wall_quat_[N_QUAT * m], &wall_spin_[3 * m], dt);
}

/* ----------------------------------------------------------------------
   law fresh_area: sphere-sphere contacts between different bodies.  For each
   touching pair, S = pi R* delta f_imp and a = sqrt(R* delta f_qs) (the real
   modulus, docs/model.md "Inputs per step"), computed with operands symmetric
   in i and j so that the two owners of a pair take bit-identical steps
------------------------------------------------------------------------- */

void FixTribocharge::pair_contacts_fresh()
{
  const int nlocal = atom->nlocal;
  const bool all = igroup == 0;
  for (int i = 0; i < nlocal; i++) flags_[i][1] = 0;
  NeighList *list = force->pair->list;
  if (list == NULL) return;
  double **x = atom->x;
  double *radius = atom->radius;
  int *type = atom->type;
  int *mask = atom->mask;
  const int n1 = ntypes_ + 1;
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    if (!all && !(mask[i] & groupbit)) continue;
    const int *jlist = list->firstneigh[i];
    const int jnum = list->numneigh[i];
    const int body_i = fix_ms_ ? fix_ms_->belongs_to(i) : -1;
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      if (!all && !(mask[j] & groupbit)) continue;
      const double dx = x[i][0] - x[j][0];
      const double dy = x[i][1] - x[j][1];
      const double dz = x[i][2] - x[j][2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double radsum = radius[i] + radius[j];
      if (rsq >= radsum * radsum || rsq == 0.0) continue;  // coincident centres: no normal
      if (fix_ms_ && body_i >= 0 && fix_ms_->belongs_to(j) == body_i) continue;
      const double dist = std::sqrt(rsq);
      const double overlap = radsum - dist;
      const double rstar = tk::effective_radius(radius[i], radius[j]);
      const int t = type[i] * n1 + type[j];
      const double area = tk::hertz_area(rstar, overlap) * pair_fimp_[t];
      const double a = std::sqrt(rstar * overlap * pair_fqs_[t]);
      if (i < nlocal) fresh_pair_side(i, j, area, a, dist);
      if (j < nlocal) fresh_pair_side(j, i, area, a, dist);
    }
  }
}

/* ----------------------------------------------------------------------
   one step of the episode of local sphere s with sphere o (local or ghost):
   points R n in each sphere's body frame, dV_s with the charges at the start
   of the step, dq_s = k_s (dS_grow dV_run + dS_travel dV_s) (fresh_area_kernel.h)
------------------------------------------------------------------------- */

void FixTribocharge::fresh_pair_side(int s, int o, double area, double a, double dist)
{
  double **x = atom->x;
  double *radius = atom->radius;
  const double tag_o = static_cast<double>(atom->tag[o]);
  double *row = state_[s];
  int np = flags_[s][0] & 0xff;
  int k = 0;
  double *st = row + col_fresh_pair_;
  for (; k < np; k++, st += fa::STATE_SIZE)
    if (st[fa::PARTNER] == tag_o) break;
  if (k == np) {
    if (np < MAXPARTNER) {
      np++;
    } else {
      // every slot is taken: reuse a closed episode (its partner is near but not touching)
      st = row + col_fresh_pair_;
      for (k = 0; k < np; k++, st += fa::STATE_SIZE)
        if (st[fa::OPEN] != 1.0) break;
      if (k == np) {
        char msg[256];
        std::snprintf(msg, sizeof(msg), "atom %d touches more than %d spheres at once",
                      atom->tag[s], MAXPARTNER);
        error_one(FLERR, msg);
      }
    }
    fa::fresh_area_init(st);
    row[col_npartner_] = np;
    flags_[s][0] = (flags_[s][0] & ~0xff) | np;
  }
  flags_[s][1] |= 1 << k;
  const double n_s[3] = {(x[o][0] - x[s][0]) / dist, (x[o][1] - x[s][1]) / dist,
                         (x[o][2] - x[s][2]) / dist};
  const double n_o[3] = {(x[s][0] - x[o][0]) / dist, (x[s][1] - x[o][1]) / dist,
                         (x[s][2] - x[o][2]) / dist};
  double p_s[3], p_o[3];
  fa::body_point(row + col_quat_, radius[s], n_s, p_s);
  fa::body_point(state_[o] + col_quat_, radius[o], n_o, p_o);
  const int ts = atom->type[s], to = atom->type[o];
  const double dv = tk::pair_transfer(row[COL_Q], a_sp_[ts], phi_type_[ts], state_[o][COL_Q],
                                      a_sp_[to], phi_type_[to], 1.0, 1.0, gap_pair_);
  const fa::Step step = fa::fresh_area_step(st, tag_o, area, a, p_s, p_o, dv);
  if (step.new_episode) {
    row[COL_NPAIR] += 1.0;
    n_pair_part_ += 1.0;  // both spheres count it: halved in reduce_globals
  }
  const double fresh = step.grow + step.travel;
  if (fresh > 0.0) {
    const double g = tk::pair_gain(k_s_, fresh, gap_pair_, a_sp_[ts], a_sp_[to]);
    const double dq = fa::fresh_area_charge(k_s_, step, dv) * tk::gain_cap_scale(g, gain_cap_);
    transfers_.push_back(std::make_pair(s, dq));
    tally_gain(g, atom->tag[s] < atom->tag[o]);  // count each pair once
  }
}

/* ----------------------------------------------------------------------
   law fresh_area: an episode whose pair did not touch this step is closed; it
   is dropped once the pair has left the neighbour list's reach (centres
   farther apart than r_i + r_j + skin, or the partner not on this rank)
------------------------------------------------------------------------- */

void FixTribocharge::end_fresh_pairs()
{
  const int nlocal = atom->nlocal;
  double **x = atom->x;
  double *radius = atom->radius;
  const double skin = neighbor->skin;
  for (int i = 0; i < nlocal; i++) {
    int np = flags_[i][0] & 0xff;
    if (np == 0) continue;
    unsigned int seen = static_cast<unsigned int>(flags_[i][1]);
    if (seen == (1u << np) - 1u) continue;  // all still in contact
    double *row = state_[i];
    for (int k = np - 1; k >= 0; k--) {
      if ((seen >> k) & 1u) continue;
      double *st = row + col_fresh_pair_ + fa::STATE_SIZE * k;
      fa::fresh_area_close(st);
      const int j = atom->map(static_cast<int>(st[fa::PARTNER]));
      if (j >= 0) {
        const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1], dz = x[i][2] - x[j][2];
        const double reach = radius[i] + radius[j] + skin;
        if (dx * dx + dy * dy + dz * dz <= reach * reach) continue;  // kept
      }
      // drop slot k: move the last slot (already examined) into it
      double *last = row + col_fresh_pair_ + fa::STATE_SIZE * (np - 1);
      if (last != st) std::memcpy(st, last, sizeof(double) * fa::STATE_SIZE);
      std::fill(last, last + fa::STATE_SIZE, 0.0);
      if ((seen >> (np - 1)) & 1u) seen |= 1u << k;
      else seen &= ~(1u << k);
      seen &= ~(1u << (np - 1));
      np--;
    }
    row[col_npartner_] = np;
    flags_[i][0] = (flags_[i][0] & ~0xff) | np;
  }
}

/* ----------------------------------------------------------------------
   law fresh_area: the episode of local sphere i with mesh m (partner id m + 1).
   overlap: the largest over the touched facets [m] (0: not touching); nsum,
   wsum: the overlap-weighted sum of the unit vectors to the facets' closest
   points and the sum of the overlaps.  With `surface_ang_vel` the normal is
   taken in the mesh's co-rotating frame, p = R Q_i^T R_wall(t) n
------------------------------------------------------------------------- */

void FixTribocharge::fresh_wall(int i, int m, double overlap, const double *nsum, double wsum)
{
  double *row = state_[i];
  double *st = row + col_fresh_wall_ + fa::STATE_SIZE * m;
  const int bit = 1 << (8 + m);
  if (!(overlap > 0.0)) {
    if (flags_[i][0] & bit) {  // separation
      fa::fresh_area_close(st);
      row[COL_LAST_AREA] = row[col_wall_area_ + m];
      row[COL_LAST_OVERLAP] = row[col_wall_overlap_ + m];
      row[col_wall_area_ + m] = 0.0;
      row[col_wall_overlap_ + m] = 0.0;
      flags_[i][0] &= ~bit;
    }
    return;
  }
  flags_[i][0] |= bit;
  const double r = atom->radius[i];
  const int ti = atom->type[i], t = m * (ntypes_ + 1) + ti;
  const double area = tk::hertz_area(r, overlap) * wall_fimp_[t];
  const double a = std::sqrt(r * overlap * wall_fqs_[t]);
  double p[3] = {st[fa::POINT], st[fa::POINT + 1], st[fa::POINT + 2]};
  const double len = std::sqrt(nsum[0] * nsum[0] + nsum[1] * nsum[1] + nsum[2] * nsum[2]);
  // an undefined mean normal (opposite facets cancel): the point of the last step stays
  if (len > NORMAL_CANCEL * wsum && std::isfinite(len)) {
    const double n[3] = {nsum[0] / len, nsum[1] / len, nsum[2] / len};
    double n_frame[3];
    fa::quat_rotate(&wall_quat_[N_QUAT * m], n, n_frame);  // identity but for surface_ang_vel
    fa::body_point(row + col_quat_, r, n_frame, p);
  }
  const double dv = tk::wall_transfer(row[COL_Q], a_sp_[ti], 1.0, 1.0,
                                      phi_mesh_[m] - phi_type_[ti], gap_wall_, image_factor_);
  // partner id m + 1: a state never used (all zero) starts a new episode
  const fa::Step step = fa::fresh_area_step(st, m + 1.0, area, a, p, NULL, dv);
  if (step.new_episode) {
    row[COL_NWALL] += 1.0;
    n_wall_part_ += 1.0;
  }
  row[col_wall_area_ + m] = st[fa::S_MAX];
  if (overlap > row[col_wall_overlap_ + m]) row[col_wall_overlap_ + m] = overlap;
  const double fresh = step.grow + step.travel;
  if (fresh > 0.0) {
    const double g = tk::wall_gain(k_s_, fresh, gap_wall_, image_factor_, a_sp_[ti]);
    const double dq = fa::fresh_area_charge(k_s_, step, dv) * tk::gain_cap_scale(g, gain_cap_);
    transfers_.push_back(std::make_pair(i, dq));
    wall_charge_part_[m] -= dq;
    tally_gain(g, true);
  }
}

/* ---------------------------------------------------------------------- */

/* ---------------------------------------------------------------------- */

void FixTribocharge::reduce_globals()
{
  if (reduced_valid_) return;
  // reduced_: [m] mesh charges, [M] particle charge, [M+1] wall collisions, [M+2] pair
  // collisions, [M+3] transfers with g > 1, [M+4] largest g, [M+5] wall renewals,
  // [M+6] pair renewals (M = nmesh_)
  const int n = nmesh_ + 4;
  std::vector<double> part(n + 2, 0.0);
  for (int m = 0; m < nmesh_; m++) part[m] = wall_charge_part_[m];
  double qsum = 0.0;
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) qsum += state_[i][COL_Q];
  part[nmesh_] = qsum;
  part[nmesh_ + 1] = n_wall_part_;
  part[nmesh_ + 2] = n_pair_part_;
  part[nmesh_ + 3] = n_over_part_;
  part[n] = n_wall_renew_part_;
  part[n + 1] = n_pair_renew_part_;
  std::vector<double> sums(n + 2, 0.0);
  MPI_Allreduce(&part[0], &sums[0], n + 2, MPI_DOUBLE, MPI_SUM, world);
  reduced_.assign(n + 3, 0.0);
  for (int k = 0; k < n; k++) reduced_[k] = sums[k];
  MPI_Allreduce(&gmax_part_, &reduced_[n], 1, MPI_DOUBLE, MPI_MAX, world);
  reduced_[n + 1] = n_wall_renew_base_ + sums[n];
  reduced_[n + 2] = n_pair_renew_base_ + 0.5 * sums[n + 1];
  for (int m = 0; m < nmesh_; m++) reduced_[m] += wall_charge_base_[m];
  reduced_[nmesh_ + 1] += n_wall_base_;
  reduced_[nmesh_ + 2] = n_pair_base_ + 0.5 * reduced_[nmesh_ + 2];
  reduced_[nmesh_ + 3] += n_over_base_;
  reduced_[n] = std::max(reduced_[n], gmax_base_);
  reduced_valid_ = true;
}

/* ----------------------------------------------------------------------
   f_tribo[k] (n = k - 1): [1] wall charge [C], [2] particle charge [C], [3] wall
   collisions, [4] pair collisions, [5] largest gain, [6] transfers with g > 1,
   [7] wall renewals, [8] pair renewals, [8+m] charge of mesh m = 1..M [C]
------------------------------------------------------------------------- */

double FixTribocharge::compute_vector(int n)
{
  reduce_globals();
  switch (n) {
    case 0: {
      double s = 0.0;
      for (int m = 0; m < nmesh_; m++) s += reduced_[m];
      return s;
    }
    case 1: return reduced_[nmesh_];
    case 2: return reduced_[nmesh_ + 1];
    case 3: return reduced_[nmesh_ + 2];
    case 4: return reduced_[nmesh_ + 4];
    case 5: return reduced_[nmesh_ + 3];
    case IDX_WALL_RENEW: return reduced_[nmesh_ + 5];
    case IDX_PAIR_RENEW: return reduced_[nmesh_ + 6];
    default: return reduced_[n - N_GLOBAL_FIXED];  // mesh charges
  }
}

/* ---------------------------------------------------------------------- */

void FixTribocharge::post_run()
{
  reduced_valid_ = false;
  reduce_globals();
  const bigint nover = static_cast<bigint>(reduced_[nmesh_ + 3]);
  if (nover > n_over_warned_ && comm->me == 0) {
    char msg[512];
    std::snprintf(msg, sizeof(msg),
                  "fix tribocharge: %.0f transfers had gain g > 1 (largest g = %.4g): the "
                  "charge overshoots equilibrium (g > 2 diverges); reduce k_s, use "
                  "'stiffness_correction', or set 'gain_cap'",
                  reduced_[nmesh_ + 3], reduced_[nmesh_ + 4]);
    error->warning(FLERR, msg);
  }
  n_over_warned_ = nover;
  double lost = 0.0;
  MPI_Allreduce(&n_lost_part_, &lost, 1, MPI_DOUBLE, MPI_SUM, world);
  if (lost > 0.0 && comm->me == 0) {
    char msg[256];
    std::snprintf(msg, sizeof(msg),
                  "fix tribocharge: %.0f sphere-sphere collisions ended without transfer because "
                  "the partner was deleted or left the ghost region (increase the skin?)", lost);
    error->warning(FLERR, msg);
  }
  n_lost_part_ = 0.0;
}

/* ---------------------------------------------------------------------- */

void FixTribocharge::grow_arrays(int nmax)
{
  // AtomVec::grow has already set atom->nmax, so the old size is tracked here
  const int old = nmax_;
  memory->grow(state_, nmax, ncol_, "fix_tribocharge:state");
  memory->grow(flags_, nmax, 2, "fix_tribocharge:flags");
  array_atom = state_;
  for (int i = std::min(old, nmax); i < nmax; i++) {
    std::fill(state_[i], state_[i] + ncol_, 0.0);
    flags_[i][0] = flags_[i][1] = 0;
  }
  nmax_ = nmax;
}

/* ---------------------------------------------------------------------- */

void FixTribocharge::copy_arrays(int i, int j, int)
{
  std::memcpy(state_[j], state_[i], sizeof(double) * ncol_);
  flags_[j][0] = flags_[i][0];
  flags_[j][1] = flags_[i][1];
}

/* ----------------------------------------------------------------------
   a new atom (insertion) starts uncharged, with no running collisions
------------------------------------------------------------------------- */

void FixTribocharge::set_arrays(int i)
{
  std::fill(state_[i], state_[i] + ncol_, 0.0);
  flags_[i][0] = flags_[i][1] = 0;
}

/* ---------------------------------------------------------------------- */

int FixTribocharge::pack_exchange(int i, double *buf)
{
  std::memcpy(buf, state_[i], sizeof(double) * ncol_);
  return ncol_;
}

/* ---------------------------------------------------------------------- */

int FixTribocharge::unpack_exchange(int nlocal, double *buf)
{
  std::memcpy(state_[nlocal], buf, sizeof(double) * ncol_);
  flags_[nlocal][0] = flags_from_row(nlocal);
  flags_[nlocal][1] = 0;
  return ncol_;
}

/* ---------------------------------------------------------------------- */

int FixTribocharge::pack_restart(int i, double *buf)
{
  buf[0] = ncol_ + 1;
  std::memcpy(buf + 1, state_[i], sizeof(double) * ncol_);
  return ncol_ + 1;
}

/* ---------------------------------------------------------------------- */

void FixTribocharge::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  const int n = static_cast<int>(extra[nlocal][m]) - 1;
  // rows written without (F = 0) or with rolling renewal are both accepted: renewal state
  // missing from the file starts at zero (each running contact stores its normal first),
  // renewal state in the file is dropped when the fix now runs without renewal
  const int n_renew = ncol_base_ + N_RENEW * (nmesh_ + MAXPARTNER);
  const int n_fresh = ncol_base_ + N_QUAT + fa::STATE_SIZE * (nmesh_ + MAXPARTNER);
  if (n != ncol_base_ && n != n_renew && n != n_fresh) {
    // per atom and per rank (a rank may hold no atom): abort from here, no collective call
    char msg[512];
    std::snprintf(msg, sizeof(msg),
                  "restart file holds per-atom data of another layout for atom %d (%d values, "
                  "expected %d, %d or %d: a different 'n_meshes' or plugin version); re-declare "
                  "the fix with the same 'n_meshes'", atom->tag[nlocal], n, ncol_base_, n_renew,
                  n_fresh);
    error_one(FLERR, msg);
  }
  // the columns after ncol_base_ only when the file has this fix's layout (renewal state,
  // or the fresh-area quaternion and episodes), else they start at zero
  const int ncopy = n == ncol_ ? ncol_ : ncol_base_;
  std::memcpy(state_[nlocal], &extra[nlocal][m + 1], sizeof(double) * ncopy);
  std::fill(state_[nlocal] + ncopy, state_[nlocal] + ncol_, 0.0);
  if ((n == n_fresh) != fresh_) {
    // the law changed at the restart: running collisions and episodes are dropped (the
    // collision law's partner slots and the fresh-area episodes share col_npartner_)
    std::fill(state_[nlocal] + col_wall_area_, state_[nlocal] + ncol_base_, 0.0);
  }
  flags_[nlocal][0] = flags_from_row(nlocal);
  flags_[nlocal][1] = 0;
}

/* ---------------------------------------------------------------------- */

int FixTribocharge::size_restart(int)
{
  return ncol_ + 1;
}

/* ---------------------------------------------------------------------- */

int FixTribocharge::maxsize_restart()
{
  return ncol_ + 1;
}

/* ----------------------------------------------------------------------
   global state: version, nmesh, wall charge per mesh, counts, gain record
------------------------------------------------------------------------- */

void FixTribocharge::write_restart(FILE *fp)
{
  reduced_valid_ = false;
  reduce_globals();  // collective: Modify::write_restart calls every rank
  std::vector<double> list;
  // without renewal counts the layout of version 1 (files as before rolling_renewal)
  const bool renew_counts =
    fresh_ || reduced_[nmesh_ + 5] != 0.0 || reduced_[nmesh_ + 6] != 0.0;
  list.push_back(fresh_ ? RESTART_VERSION_FRESH
                        : (renew_counts ? RESTART_VERSION_RENEW : RESTART_VERSION));
  list.push_back(nmesh_);
  for (int m = 0; m < nmesh_; m++) list.push_back(reduced_[m]);
  list.push_back(reduced_[nmesh_ + 1]);
  list.push_back(reduced_[nmesh_ + 2]);
  list.push_back(reduced_[nmesh_ + 4]);
  list.push_back(reduced_[nmesh_ + 3]);
  if (renew_counts) {
    list.push_back(reduced_[nmesh_ + 5]);
    list.push_back(reduced_[nmesh_ + 6]);
  }
  if (fresh_)  // law fresh_area: each mesh's co-rotating frame (identical on every rank)
    for (int k = 0; k < N_QUAT * nmesh_; k++) list.push_back(wall_quat_[k]);
  if (comm->me == 0) {
    const int size = static_cast<int>(list.size() * sizeof(double));
    std::fwrite(&size, sizeof(int), 1, fp);
    std::fwrite(&list[0], sizeof(double), list.size(), fp);
  }
}

/* ---------------------------------------------------------------------- */

void FixTribocharge::restart(char *buf)
{
  double *list = reinterpret_cast<double *>(buf);
  if (list[0] != RESTART_VERSION && list[0] != RESTART_VERSION_RENEW &&
      list[0] != RESTART_VERSION_FRESH)
    error->fix_error(FLERR, this, "restart data written by an incompatible version");
  if (static_cast<int>(list[1]) != nmesh_)
    error->fix_error(FLERR, this,
                     "restart file holds wall charges for a different number of meshes; "
                     "re-declare the fix with the same 'n_meshes'");
  int k = 2;
  for (int m = 0; m < nmesh_; m++) {
    wall_charge_base_[m] = list[k++];
    wall_charge_part_[m] = 0.0;
  }
  n_wall_base_ = list[k++];
  n_pair_base_ = list[k++];
  gmax_base_ = list[k++];
  n_over_base_ = list[k++];
  n_wall_renew_base_ = n_pair_renew_base_ = 0.0;
  if (list[0] == RESTART_VERSION_RENEW || list[0] == RESTART_VERSION_FRESH) {
    n_wall_renew_base_ = list[k++];
    n_pair_renew_base_ = list[k++];
  }
  wall_quat_.assign(N_QUAT * nmesh_, 0.0);
  if (list[0] == RESTART_VERSION_FRESH && fresh_)
    for (int q = 0; q < N_QUAT * nmesh_; q++) wall_quat_[q] = list[k++];
  n_wall_part_ = n_pair_part_ = gmax_part_ = n_over_part_ = 0.0;
  n_wall_renew_part_ = n_pair_renew_part_ = 0.0;
  n_over_warned_ = static_cast<bigint>(n_over_base_);
  init_charge_pending_ = false;  // charges come from the restart file
  reduced_valid_ = false;
}

/* ---------------------------------------------------------------------- */

int FixTribocharge::pack_comm(int n, int *list, double *buf, int, int *)
{
  if (fresh_) {  // charge and orientation quaternion
    for (int k = 0; k < n; k++) {
      const double *row = state_[list[k]];
      double *b = buf + (1 + N_QUAT) * k;
      b[0] = row[COL_Q];
      for (int c = 0; c < N_QUAT; c++) b[1 + c] = row[col_quat_ + c];
    }
    return 1 + N_QUAT;
  }
  for (int k = 0; k < n; k++) buf[k] = state_[list[k]][COL_Q];
  return 1;  // LIGGGHTS 3.8: values per atom, not the total
}

/* ---------------------------------------------------------------------- */

void FixTribocharge::unpack_comm(int n, int first, double *buf)
{
  if (fresh_) {
    for (int k = 0; k < n; k++) {
      double *row = state_[first + k];
      const double *b = buf + (1 + N_QUAT) * k;
      row[COL_Q] = b[0];
      for (int c = 0; c < N_QUAT; c++) row[col_quat_ + c] = b[1 + c];
    }
    return;
  }
  for (int k = 0; k < n; k++) state_[first + k][COL_Q] = buf[k];
}

/* ---------------------------------------------------------------------- */

double FixTribocharge::memory_usage()
{
  return static_cast<double>(atom->nmax) * (ncol_ * sizeof(double) + 2 * sizeof(int)) +
         transfers_.capacity() * sizeof(std::pair<int, double>) +
         0.0;
}
