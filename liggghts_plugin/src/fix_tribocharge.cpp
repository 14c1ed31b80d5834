/* ----------------------------------------------------------------------
   tribodem: fix tribocharge for Debian's LIGGGHTS 3.8 (units si).

   Per collision (first touch to separation) of a primary sphere with a
   primary sphere of another body, or with a wall mesh, the largest Hertz
   contact area S_m is tracked and the charge
       dq = k_s S_m dV                         (docs/model.md)
   moves once, at separation.  The law itself is in tribocharge_kernel.h, the
   per-contact state machine (largest area, renewal, hybrid flag, transfers)
   in contact_state.h; this file only finds contacts and moves data.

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
     col_wall_renew_ + 5m: the renewal state (contact_state.h) of the running collision with
       mesh m: rolled length L [m], contact normal of the previous step (3; 0 0 0: none yet),
       renewed flag (1: it has renewed, selects the quasi-static factor under hybrid) |
     col_pair_renew_ + 5k: the same for partner slot k (normal from the lower to the higher tag)
   and, only with law fresh_area (fresh_; excludes rolling renewal):
     col_quat_ + 0..3: orientation quaternion (w x y z), integrated from omega each step |
     col_fresh_wall_ + 19m: episode state of mesh m (fresh_area_kernel.h, partner id m+1) |
     col_fresh_pair_ + 19k: episode state of pair slot k (partner tag in its field PARTNER),
       col_npartner_ counting the slots in use

   law fresh_area (docs/fix_tribocharge.md): every touching contact each step calls
   fresh_area_step with S = pi R* delta f_imp and a = sqrt(R* delta f_qs) (real modulus), the
   contact point R Q^T n in the body frame (walls with surface_ang_vel: the co-rotating
   frame), dV from the charges at the start of the step; dq = k_s (dS_grow dV_run +
   dS_travel dV) at once.  Pair episodes are dropped beyond r_i + r_j + skin.  Keyword
   fresh_travel path|footprint: the kernel's travel rule (docs/model.md, "Travel at the
   footprint's resolution").  With
   contact_radius rho_T (docs/model.md#contact-radius-of-the-fresh-area-law) the sphere's
   radius r is replaced by rho in these inputs: a x (rho/r)^(1/3), S x (rho/r)^(2/3) (pairs:
   rho* / R*), the point rho Q^T n.  Keyword wall_travel either (docs/model.md#travel-over-the-wall):
   a wall episode's partner point is the contact point in the wall's frame, w = R_wall(t)^T
   (x + r n) (mesh_spin: the co-rotating frame; mesh_rotation ID W a: a mesh turned by fix
   move/mesh rotate about a through 0 0 0, R_wall(t) the rotation by the sum of W dt), so the kernel's
   travel is max(|dp|, |dw|) as for a pair.

   Rolling renewal (keyword rolling_renewal F): each step a contact persists, the surface
   rolled through it, L += R |dn - dt (omega x n)| (pair: the larger of both spheres), and
   when L >= F 2a (a = sqrt(S/pi), S the current area) the charge moves as at a separation
   with the S_m so far, then S_m = S, L = 0.  With F = 0 none of this code runs.
   stiffness_correction hybrid (docs/model.md#hybrid-correction): S_m is kept uncorrected
   and scaled at the transfer, by the impact factor for a plain collision and by the
   quasi-static one for a segment that touched a renewal (the renewed flag of the renewal
   state); the renewal length uses the quasi-static-corrected area.
   Wall contacts with a static mesh that has `surface_ang_vel`
   (docs/model.md#walls-with-a-surface-angular-velocity): omega is replaced by omega - Omega_wall,
   Omega_wall = W a/|a| from the keyword `mesh_spin ID W ax ay az` (the deck repeats the
   values of the mesh's surface_ang_vel); its facets stand for the drum in the co-rotating
   frame.  Moving meshes (fix move/mesh) and `surface_vel`: Omega_wall = 0.
   Material values per atom type are read in init() from `fix property/global ...
   peratomtype` (workFunction [V], youngsModulusOriginal [Pa]), or from the deprecated
   keywords work_function / youngs_real.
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

#include "contact_state.h"
#include "fresh_area_kernel.h"
#include "tribocharge_kernel.h"

using namespace LAMMPS_NS;
namespace tk = tribodem::kernel;
namespace fa = tribodem::fresh;
namespace ct = tribodem::contact;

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
// ... and the meshes' frame quaternions (law fresh_area); 4: episodes of 19 doubles (the
// footprint anchor appended), 3: of 12 (refused under law fresh_area); 5 (only with a
// mesh_rotation; else 4 as before): as 4 with each mesh's mesh_rotation angle appended
const double RESTART_VERSION_FRESH_ANGLE = 5.0;
const double RESTART_VERSION_FRESH = 4.0;
const double RESTART_VERSION_FRESH_12 = 3.0;
const int FRESH_STATE_SIZE_12 = 12;  // episode doubles of restart version 3
const int N_QUAT = 4;                     // doubles of a quaternion
const int N_RENEW = ct::RENEW_SIZE;       // renewal doubles per mesh and per partner slot
/* per contact in restart files of builds before the renewed flag had its own field: L, then
   the previous normal, scaled by 2 (exactly) once the contact had renewed under hybrid */
const int N_RENEW_V1 = 4;
const int PAIR_SLOT = 2;                  // collision law: partner tag, S_m [m^2]
// paper values (Pei et al. 2015, Table 3), used when a keyword is omitted
const double DEFAULT_GAP_WALL = 130e-9;      // [m]
const double DEFAULT_GAP_PARTICLE = 260e-9;  // [m]
const double DEFAULT_IMAGE_FACTOR = 2.0;     // conductive wall [1]
// a_sp_radius: an atom's radius matches a table radius r when |radius - r| <= tol r
const double ASP_RADIUS_TOL = 1e-9;

/* contact_radius: the factor (rho/r)^(1/3) of the contact radius a when the curvature
   radius rho [m] replaces the radius r [m] at the same force (Hertz: a ~ (F r)^(1/3)); its
   square scales the area S.  Exactly 1 when rho == r (a single sphere: results unchanged
   bit for bit).  docs/model.md#contact-radius-of-the-fresh-area-law */
inline double contact_radius_factor(double rho, double r)
{
  return rho == r ? 1.0 : std::pow(rho / r, 1.0 / 3.0);
}
// pair loops: candidate pairs lie within r_i + r_j + this x skin (update_candidates)
const double CANDIDATE_MARGIN = 0.5;
// end_pair_contacts: a closed episode within reach - this x margin is kept for the epoch
// (the distance changes by < 1 margin within one; the rest covers rounding)
const double KEPT_SAFETY = 1.25;
// pair loops: rows of the touching pair this many pairs ahead are fetched (prefetch_pair)
const int PAIR_PREFETCH = 8;
}  // namespace

/* ---------------------------------------------------------------------- */

FixTribocharge::FixTribocharge(LAMMPS *lmp, int narg, char **arg) :
  Fix(lmp, narg, arg), renew_(false), fresh_(false), stiffness_mode_(STIFF_NONE),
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
  law_.k_s = -1.0;
  law_.gap_wall = DEFAULT_GAP_WALL;
  law_.gap_pair = DEFAULT_GAP_PARTICLE;
  law_.image_factor = DEFAULT_IMAGE_FACTOR;
  law_.gain_cap = 0.0;
  renewal_.factor = 0.0;
  renewal_.dt = 0.0;
  n_lost_part_ = 0.0;
  uniform_pair_factor_ = 1.0;
  hybrid_ = false;
  phi_keyword_ = e_real_keyword_ = false;
  ntypes_ = atom->ntypes;
  parse_args(narg, arg);

  col_wall_area_ = N_OUTPUT_COLS;
  col_wall_overlap_ = col_wall_area_ + nmesh_;
  col_npartner_ = col_wall_overlap_ + nmesh_;
  col_partner_ = col_npartner_ + 1;
  ncol_base_ = col_partner_ + PAIR_SLOT * MAXPARTNER;
  ncol_ = ncol_base_;
  renew_ = renewal_.factor > 0.0;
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
  wall_angle_.assign(nmesh_, 0.0);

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
  Given given = {false, false, false, false, false};
  phi_type_.assign(ntypes_ + 1, 0.0);
  a_sp_.assign(ntypes_ + 1, 0.0);
  asp_table_.assign(ntypes_ + 1, std::vector<std::pair<double, double> >());
  e_real_.assign(ntypes_ + 1, 0.0);

  int iarg = 3;
  while (iarg < narg) {
    int used = parse_number_keyword(arg, iarg, narg);
    if (!used) used = parse_type_keyword(arg, iarg, narg, given);
    if (!used) used = parse_mesh_keyword(arg, iarg, narg, given);
    if (!used) used = parse_mode_keyword(arg, iarg, narg);
    if (!used) used = parse_asp_radius_keyword(arg, iarg, narg);
    if (!used) used = parse_contact_radius_keyword(arg, iarg, narg);
    if (!used) used = parse_spin_keyword(arg, iarg, narg);
    if (!used) {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "unknown keyword '%s' (allowed: k_s work_function a_sp a_sp_radius gap_wall "
                    "gap_particle image_factor n_meshes meshes wall_work_function mesh_spin "
                    "stiffness_correction youngs_real gain_cap initial_charge rolling_renewal law "
                    "fresh_travel contact_radius wall_travel mesh_rotation)",
                    arg[iarg]);
      error->fix_error(FLERR, this, msg);
    }
    iarg += used;
  }
  check_args(given);
}

/* ----------------------------------------------------------------------
   keywords with one number: k_s, the gaps, image_factor, rolling_renewal, gain_cap;
   returns the words used (0: not one of them)
------------------------------------------------------------------------- */

int FixTribocharge::parse_number_keyword(char **arg, int iarg, int narg)
{
  const char *kw = arg[iarg];
  if (std::strcmp(kw, "k_s") == 0) {
    law_.k_s = parse_double(arg, iarg + 1, narg, kw, "C m^-2 V^-1", true);
  } else if (std::strcmp(kw, "gap_wall") == 0) {
    law_.gap_wall = parse_double(arg, iarg + 1, narg, kw, "m", true);
  } else if (std::strcmp(kw, "gap_particle") == 0) {
    law_.gap_pair = parse_double(arg, iarg + 1, narg, kw, "m", true);
  } else if (std::strcmp(kw, "image_factor") == 0) {
    law_.image_factor = parse_double(arg, iarg + 1, narg, kw, "dimensionless", true);
  } else if (std::strcmp(kw, "rolling_renewal") == 0) {
    renewal_.factor = parse_double(arg, iarg + 1, narg, kw, "dimensionless renewal factor F",
                                   false);
    if (renewal_.factor < 0.0) {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "keyword 'rolling_renewal' must be >= 0 (0: off), got %s", arg[iarg + 1]);
      error->fix_error(FLERR, this, msg);
    }
  } else if (std::strcmp(kw, "gain_cap") == 0) {
    if (iarg + 1 < narg && std::strcmp(arg[iarg + 1], "none") == 0) law_.gain_cap = 0.0;
    else law_.gain_cap = parse_double(arg, iarg + 1, narg, kw, "dimensionless, or 'none'", true);
  } else {
    return 0;
  }
  return 2;
}

/* ----------------------------------------------------------------------
   keywords with one value per atom type: work_function, a_sp, youngs_real
------------------------------------------------------------------------- */

int FixTribocharge::parse_type_keyword(char **arg, int iarg, int narg, Given &given)
{
  const char *kw = arg[iarg];
  if (std::strcmp(kw, "work_function") != 0 && std::strcmp(kw, "a_sp") != 0 &&
      std::strcmp(kw, "youngs_real") != 0)
    return 0;
  const bool is_phi = kw[0] == 'w', is_asp = kw[0] == 'a';
  const char *unit = is_phi ? "V" : (is_asp ? "m^2" : "Pa");
  if (iarg + ntypes_ >= narg) {
    char msg[512];
    std::snprintf(msg, sizeof(msg), "keyword '%s' expects %d values (%s), one per atom type",
                  kw, ntypes_, unit);
    error->fix_error(FLERR, this, msg);
  }
  std::vector<double> &values = is_phi ? phi_type_ : (is_asp ? a_sp_ : e_real_);
  for (int t = 1; t <= ntypes_; t++)
    values[t] = parse_double(arg, iarg + t, narg, kw, unit, !is_phi);
  (is_phi ? given.phi : (is_asp ? given.asp : given.e_real)) = true;
  return 1 + ntypes_;
}

/* ----------------------------------------------------------------------
   wall keywords: n_meshes, meshes, wall_work_function
------------------------------------------------------------------------- */

int FixTribocharge::parse_mesh_keyword(char **arg, int iarg, int narg, Given &given)
{
  const char *kw = arg[iarg];
  if (std::strcmp(kw, "n_meshes") == 0) {
    const double v = parse_double(arg, iarg + 1, narg, kw, "count", false);
    if (v < 0 || v != std::floor(v))
      error->fix_error(FLERR, this, "keyword 'n_meshes' expects a whole number >= 0");
    nmesh_ = static_cast<int>(v);
    if (nmesh_ > MAXMESH) {
      char msg[512];
      std::snprintf(msg, sizeof(msg), "keyword 'n_meshes' allows at most %d meshes, got %d",
                    MAXMESH, nmesh_);
      error->fix_error(FLERR, this, msg);
    }
    return 2;
  }
  if (std::strcmp(kw, "meshes") == 0) {
    if (iarg + nmesh_ >= narg || nmesh_ == 0)
      error->fix_error(FLERR, this,
                       "keyword 'meshes' expects the IDs of 'n_meshes' fix mesh/surface; "
                       "give 'n_meshes N' first");
    mesh_ids_.clear();
    for (int m = 0; m < nmesh_; m++) mesh_ids_.push_back(arg[iarg + 1 + m]);
    given.meshes = true;
    return 1 + nmesh_;
  }
  if (std::strcmp(kw, "wall_work_function") == 0) {
    if (iarg + nmesh_ >= narg || nmesh_ == 0)
      error->fix_error(FLERR, this,
                       "keyword 'wall_work_function' expects one value (V) per mesh; "
                       "give 'n_meshes N' first");
    phi_mesh_.clear();
    for (int m = 0; m < nmesh_; m++)
      phi_mesh_.push_back(parse_double(arg, iarg + 1 + m, narg, kw, "V", false));
    given.phi_mesh = true;
    return 1 + nmesh_;
  }
  return 0;
}

/* ----------------------------------------------------------------------
   keywords with a word: stiffness_correction, law, initial_charge
------------------------------------------------------------------------- */

int FixTribocharge::parse_mode_keyword(char **arg, int iarg, int narg)
{
  char msg[512];
  const char *kw = arg[iarg];
  if (std::strcmp(kw, "stiffness_correction") == 0) {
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
    return 2;
  }
  if (std::strcmp(kw, "initial_charge") == 0) {
    if (iarg + 1 >= narg || std::strncmp(arg[iarg + 1], "v_", 2) != 0)
      error->fix_error(FLERR, this,
                       "keyword 'initial_charge' expects v_NAME, an atom-style variable of "
                       "initial charges (C)");
    init_charge_name_ = arg[iarg + 1] + 2;
    init_charge_pending_ = true;
    return 2;
  }
  if (std::strcmp(kw, "fresh_travel") == 0) {
    const char *v = iarg + 1 < narg ? arg[iarg + 1] : "";
    if (std::strcmp(v, "path") == 0) fresh_travel_ = fa::TRAVEL_PATH;
    else if (std::strcmp(v, "footprint") == 0) fresh_travel_ = fa::TRAVEL_FOOTPRINT;
    else {
      std::snprintf(msg, sizeof(msg),
                    "keyword 'fresh_travel' expects 'path' or 'footprint', got '%s'", v);
      error->fix_error(FLERR, this, msg);
    }
    fresh_travel_given_ = true;
    return 2;
  }
  if (std::strcmp(kw, "wall_travel") == 0) {
    const char *v = iarg + 1 < narg ? arg[iarg + 1] : "";
    if (std::strcmp(v, "sphere") == 0) wall_either_ = false;
    else if (std::strcmp(v, "either") == 0) wall_either_ = true;
    else {
      std::snprintf(msg, sizeof(msg),
                    "keyword 'wall_travel' expects 'sphere' or 'either', got '%s'", v);
      error->fix_error(FLERR, this, msg);
    }
    wall_travel_given_ = true;
    return 2;
  }
  if (std::strcmp(kw, "law") == 0) {
    const char *v = iarg + 1 < narg ? arg[iarg + 1] : "";
    if (std::strcmp(v, "collision") == 0) fresh_ = false;
    else if (std::strcmp(v, "fresh_area") == 0) fresh_ = true;
    else {
      std::snprintf(msg, sizeof(msg),
                    "keyword 'law' expects 'collision' or 'fresh_area', got '%s'", v);
      error->fix_error(FLERR, this, msg);
    }
    return 2;
  }
  return 0;
}

/* ----------------------------------------------------------------------
   a whole number in [lo, hi] for keyword 'a_sp_radius' (what: its name)
------------------------------------------------------------------------- */

int FixTribocharge::parse_count(char **arg, int iarg, int narg, const char *what, int lo, int hi)
{
  char msg[512];
  const double v = parse_double(arg, iarg, narg, "a_sp_radius", what, false);
  if (v != std::floor(v) || v < lo || v > hi) {
    std::snprintf(msg, sizeof(msg), "keyword 'a_sp_radius' expects %s as a whole number in "
                  "%d..%d, got %s", what, lo, hi, arg[iarg]);
    error->fix_error(FLERR, this, msg);
  }
  return static_cast<int>(v);
}

/* ----------------------------------------------------------------------
   a_sp_radius T n r_1 A_1 ... r_n A_n (repeatable, one table per type): the
   charged area A_sp [m^2] of the primary spheres of type T by their radius r [m]
------------------------------------------------------------------------- */

int FixTribocharge::parse_asp_radius_keyword(char **arg, int iarg, int narg)
{
  if (std::strcmp(arg[iarg], "a_sp_radius") != 0) return 0;
  char msg[512];
  const int t = parse_count(arg, iarg + 1, narg, "the atom type T", 1, ntypes_);
  if (!asp_table_[t].empty()) {
    std::snprintf(msg, sizeof(msg), "keyword 'a_sp_radius' gives type %d twice; give one "
                  "table per type", t);
    error->fix_error(FLERR, this, msg);
  }
  const int n = parse_count(arg, iarg + 2, narg, "the number of radii n", 1, 1 << 20);
  if (iarg + 2 + 2 * n >= narg) {
    std::snprintf(msg, sizeof(msg), "keyword 'a_sp_radius' for type %d expects %d pairs "
                  "'r A' (m, m^2), got fewer values", t, n);
    error->fix_error(FLERR, this, msg);
  }
  std::vector<std::pair<double, double> > &table = asp_table_[t];
  for (int k = 0; k < n; k++) {
    const double r = parse_double(arg, iarg + 3 + 2 * k, narg, "a_sp_radius", "radius r, m", true);
    const double a = parse_double(arg, iarg + 4 + 2 * k, narg, "a_sp_radius", "area A, m^2", true);
    table.push_back(std::make_pair(r, a));
  }
  std::sort(table.begin(), table.end());
  for (int k = 1; k < n; k++)
    if (table[k].first - table[k - 1].first <= ASP_RADIUS_TOL * table[k].first) {
      std::snprintf(msg, sizeof(msg), "keyword 'a_sp_radius' for type %d lists the radius "
                    "%.17g m twice (radii equal within a relative %g); give each radius once",
                    t, table[k].first, ASP_RADIUS_TOL);
      error->fix_error(FLERR, this, msg);
    }
  return 3 + 2 * n;
}

/* ----------------------------------------------------------------------
   contact_radius rho_1 ... rho_T (law fresh_area only): per atom type the curvature
   radius [m] of the fresh-area inputs, 0: the sphere's own radius
------------------------------------------------------------------------- */

int FixTribocharge::parse_contact_radius_keyword(char **arg, int iarg, int narg)
{
  if (std::strcmp(arg[iarg], "contact_radius") != 0) return 0;
  char msg[512];
  if (iarg + ntypes_ >= narg) {
    std::snprintf(msg, sizeof(msg), "keyword 'contact_radius' expects %d values (m, one per "
                  "atom type; 0: the sphere's own radius)", ntypes_);
    error->fix_error(FLERR, this, msg);
  }
  rho_type_.assign(ntypes_ + 1, 0.0);
  for (int t = 1; t <= ntypes_; t++) {
    rho_type_[t] = parse_double(arg, iarg + t, narg, "contact_radius", "m, 0: own radius", false);
    if (rho_type_[t] < 0.0) {
      std::snprintf(msg, sizeof(msg), "keyword 'contact_radius' must be >= 0 (m; 0: the "
                    "sphere's own radius), got %s for type %d", arg[iarg + t], t);
      error->fix_error(FLERR, this, msg);
    }
  }
  return 1 + ntypes_;
}

/* the curvature radius rho [m] of atom i (local or ghost) in the fresh-area inputs */
inline double FixTribocharge::contact_rho(int i) const
{
  const double rho = rho_type_.empty() ? 0.0 : rho_type_[atom->type[i]];
  return rho > 0.0 ? rho : atom->radius[i];
}

/* law fresh_area: the orientation quaternion (w x y z) of atom i (local or ghost) [1] */
inline double *FixTribocharge::quat(int i)
{
  return &quat_[static_cast<size_t>(N_QUAT) * i];
}

/* contact_radius_factor(rho, r), its pow skipped when (rho, r) repeat the last call's (the
   same value: every pair of a pack of one sphere size and contact radius) [1] */
inline double FixTribocharge::radius_factor(double rho, double r)
{
  if (rho == rf_rho_ && r == rf_r_) return rf_f_;
  rf_f_ = contact_radius_factor(rho, r);
  rf_rho_ = rho;
  rf_r_ = r;
  return rf_f_;
}

/* ----------------------------------------------------------------------
   mesh_spin ID W ax ay az (repeatable, once per mesh): the surface angular velocity
   Omega_wall = W a/|a| [rad/s] of the static mesh ID, whose fix mesh/surface has
   `surface_ang_vel origin o axis a omega W` (W: a number, or v_NAME, an equal-style
   variable evaluated every step as LIGGGHTS does); the origin does not enter Omega_wall
------------------------------------------------------------------------- */

int FixTribocharge::parse_spin_keyword(char **arg, int iarg, int narg)
{
  const bool rotation = std::strcmp(arg[iarg], "mesh_rotation") == 0;
  if (!rotation && std::strcmp(arg[iarg], "mesh_spin") != 0) return 0;
  const char *kw = arg[iarg];
  char msg[512];
  if (iarg + 5 >= narg) {
    if (rotation)
      error->fix_error(FLERR, this,
                       "keyword 'mesh_rotation' expects 'ID W ax ay az' (mesh ID, rad/s, axis), "
                       "the angular velocity 2 pi/period and axis of the mesh's fix move/mesh "
                       "rotate");
    error->fix_error(FLERR, this,
                     "keyword 'mesh_spin' expects 'ID W ax ay az' (mesh ID, rad/s or v_NAME, "
                     "axis), the values of the mesh's surface_ang_vel");
  }
  Spin spin;
  spin.given = true;
  spin.omega = 0.0;
  spin.ivar = -1;
  const char *w = arg[iarg + 2];
  if (!rotation && std::strncmp(w, "v_", 2) == 0 && w[2] != '\0') spin.variable = w + 2;
  else
    spin.omega = parse_double(arg, iarg + 2, narg, kw,
                              rotation ? "W, rad/s" : "W, rad/s, or v_NAME", false);
  for (int d = 0; d < 3; d++)
    spin.axis[d] = parse_double(arg, iarg + 3 + d, narg, kw, "axis component", false);
  if (spin.axis[0] == 0.0 && spin.axis[1] == 0.0 && spin.axis[2] == 0.0) {
    std::snprintf(msg, sizeof(msg), "keyword '%s': the axis is 0 0 0; give its direction", kw);
    error->fix_error(FLERR, this, msg);
  }
  (rotation ? rotation_args_ : spin_args_).push_back(std::make_pair(std::string(arg[iarg + 1]),
                                                                     spin));
  return 6;
}

/* ----------------------------------------------------------------------
   the mesh_spin of each mesh, in the order of `meshes` (no keyword: not given)
------------------------------------------------------------------------- */

void FixTribocharge::resolve_spins()
{
  resolve_mesh_list(spin_args_, spin_, "mesh_spin");
  resolve_mesh_list(rotation_args_, rotation_, "mesh_rotation");
}

/* ----------------------------------------------------------------------
   per mesh in the order of `meshes`, the (mesh ID, values) of a repeatable
   mesh keyword (mesh_spin, mesh_rotation); no keyword: not given
------------------------------------------------------------------------- */

void FixTribocharge::resolve_mesh_list(const std::vector<std::pair<std::string, Spin> > &args,
                                       std::vector<Spin> &out, const char *keyword)
{
  char msg[512];
  Spin none;
  none.given = false;
  none.omega = 0.0;
  none.ivar = -1;
  none.axis[0] = none.axis[1] = none.axis[2] = 0.0;
  out.assign(nmesh_, none);
  for (size_t k = 0; k < args.size(); k++) {
    const std::string &mid = args[k].first;
    const int m = static_cast<int>(std::find(mesh_ids_.begin(), mesh_ids_.end(), mid) -
                                   mesh_ids_.begin());
    if (m >= nmesh_) {
      std::snprintf(msg, sizeof(msg), "keyword '%s' names mesh '%s', which is not in "
                    "'meshes'", keyword, mid.c_str());
      error->fix_error(FLERR, this, msg);
    }
    if (out[m].given) {
      std::snprintf(msg, sizeof(msg), "keyword '%s' gives mesh '%s' twice; give one "
                    "per mesh", keyword, mid.c_str());
      error->fix_error(FLERR, this, msg);
    }
    out[m] = args[k].second;
  }
}

/* ----------------------------------------------------------------------
   the charged area A_sp [m^2] of atom i (local or ghost): the a_sp_radius entry
   of its type whose radius equals its radius, else a_sp of its type
------------------------------------------------------------------------- */

inline double FixTribocharge::asp(int i)
{
  const int t = atom->type[i];
  return asp_table_[t].empty() ? a_sp_[t] : asp_lookup(i, t);
}

double FixTribocharge::asp_lookup(int i, int t)
{
  const std::vector<std::pair<double, double> > &table = asp_table_[t];
  const double r = atom->radius[i];
  // the first table radius >= r, and its lower neighbour: the nearest of the two
  const std::vector<std::pair<double, double> >::const_iterator hi = std::lower_bound(
    table.begin(), table.end(), std::make_pair(r, -HUGE_VAL));
  size_t k = static_cast<size_t>(hi - table.begin());
  if (k == table.size() || (k > 0 && r - table[k - 1].first < table[k].first - r)) k--;
  const double rk = table[k].first;
  if (std::fabs(r - rk) <= ASP_RADIUS_TOL * rk) return table[k].second;
  char msg[512];
  std::snprintf(msg, sizeof(msg), "atom %d (type %d) has radius %.17g m, which is not in the "
                "'a_sp_radius' table of type %d (nearest %.17g m, relative difference %.3g > "
                "%g); list every primary-sphere radius of the type", atom->tag[i], t, r, t, rk,
                std::fabs(r - rk) / rk, ASP_RADIUS_TOL);
  error_one(FLERR, msg);
  return 0.0;
}

/* ----------------------------------------------------------------------
   every local atom of a type with an a_sp_radius table has its radius in it
   (an error at setup rather than at its first contact)
------------------------------------------------------------------------- */

void FixTribocharge::check_asp_tables()
{
  for (int i = 0; i < atom->nlocal; i++)
    if ((atom->mask[i] & groupbit) && !asp_table_[atom->type[i]].empty())
      asp_lookup(i, atom->type[i]);
}

/* ----------------------------------------------------------------------
   required keywords and their combinations
------------------------------------------------------------------------- */

void FixTribocharge::check_args(const Given &given)
{
  if (law_.k_s <= 0.0) error->fix_error(FLERR, this, "keyword 'k_s' (C m^-2 V^-1) is required");
  if (!given.asp)
    error->fix_error(FLERR, this, "keyword 'a_sp' (m^2, one value per atom type) is required");
  if (nmesh_ > 0 && !given.meshes)
    error->fix_error(FLERR, this, "'n_meshes' > 0 needs 'meshes ID ...'");
  if (nmesh_ > 0 && !given.phi_mesh)
    error->fix_error(FLERR, this,
                     "'n_meshes' > 0 needs 'wall_work_function' (V, one value per mesh)");
  if (fresh_ && renewal_.factor > 0.0)
    error->fix_error(FLERR, this,
                     "'law fresh_area' counts rolling itself; drop 'rolling_renewal' (or use "
                     "'law collision')");
  if (!fresh_ && fresh_travel_given_)
    error->fix_error(FLERR, this,
                     "keyword 'fresh_travel' is a rule of 'law fresh_area'; add 'law "
                     "fresh_area' or drop 'fresh_travel'");
  if (!rho_type_.empty() && !fresh_)
    error->fix_error(FLERR, this,
                     "keyword 'contact_radius' belongs to 'law fresh_area' (the collision law "
                     "uses the sphere's radius); add 'law fresh_area' or drop 'contact_radius'");
  if (!fresh_ && wall_travel_given_)
    error->fix_error(FLERR, this,
                     "keyword 'wall_travel' is a rule of 'law fresh_area' (the collision law "
                     "counts no travel); add 'law fresh_area' or drop 'wall_travel'");
  if (!rotation_args_.empty() && !wall_either_)
    error->fix_error(FLERR, this,
                     "keyword 'mesh_rotation' frames the wall point of 'wall_travel either'; "
                     "add 'wall_travel either' or drop 'mesh_rotation'");
  if (stiffness_mode_ == STIFF_NONE && given.e_real)
    error->fix_error(FLERR, this,
                     "'youngs_real' is given but 'stiffness_correction' is 'none'; add "
                     "'stiffness_correction impact' or 'quasistatic'");
  // work_function and youngs_real (deprecated keywords) or their fix property/global:
  // checked in init() (read_type_properties), where the properties can be found
  phi_keyword_ = given.phi;
  e_real_keyword_ = given.e_real;
  resolve_spins();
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
  check_context();
  find_multisphere();
  bind_meshes();
  read_type_properties();
  check_spins();
  check_rotations();
  if (renew_ && comm->me == 0) report_surface_spin();
  check_wall_fixes();
  build_area_factors();
  if (corner_steps_.size() != static_cast<size_t>(nmesh_)) corner_steps_.assign(nmesh_, 0.0);
  reduced_valid_ = false;
}

/* ----------------------------------------------------------------------
   what the deck must provide: newton off, a granular pair style, the atom map,
   omega (and ghost omega for rolling renewal); the atom types unchanged
------------------------------------------------------------------------- */

void FixTribocharge::check_context()
{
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
}

/* ----------------------------------------------------------------------
   exactly one fix multisphere, if any: it gives the body of local and ghost atoms
------------------------------------------------------------------------- */

void FixTribocharge::find_multisphere()
{
  fix_ms_ = NULL;
  for (int ifix = 0; ifix < modify->nfix; ifix++)
    if (std::strncmp(modify->fix[ifix]->style, "multisphere", 11) == 0) {
      if (fix_ms_)
        error->fix_error(FLERR, this, "found more than one fix multisphere; use exactly one");
      fix_ms_ = static_cast<FixMultisphere *>(modify->fix[ifix]);
    }
}

/* ----------------------------------------------------------------------
   wall meshes: each a fix mesh/surface used by a fix wall/gran
------------------------------------------------------------------------- */

void FixTribocharge::bind_meshes()
{
  char msg[512];
  meshes_.assign(nmesh_, NULL);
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
}

/* ----------------------------------------------------------------------
   one value per atom type from `fix property/global NAME peratomtype v_1 ... v_N`
   (LIGGGHTS' convention for material values); false when no such fix exists
------------------------------------------------------------------------- */

bool FixTribocharge::read_type_property(const char *name, const char *unit, bool positive,
                                        std::vector<double> &values)
{
  char msg[512];
  FixPropertyGlobal *fix = static_cast<FixPropertyGlobal *>(modify->find_fix_property(
    name, "property/global", "peratomtype", ntypes_, 0, style, false));
  if (fix == NULL) {
    if (modify->find_fix_property(name, "property/global", "peratomtype", 0, 0, style, false)) {
      std::snprintf(msg, sizeof(msg), "fix property/global %s has fewer than %d values (%s), "
                    "one per atom type", name, ntypes_, unit);
      error->fix_error(FLERR, this, msg);
    }
    return false;
  }
  const double *v = fix->get_values();
  for (int t = 1; t <= ntypes_; t++) {
    if (!std::isfinite(v[t - 1]) || (positive && !(v[t - 1] > 0.0))) {
      std::snprintf(msg, sizeof(msg), "fix property/global %s: the value of atom type %d must "
                    "be %s (%s), got %g", name, t, positive ? "> 0" : "finite", unit, v[t - 1]);
      error->fix_error(FLERR, this, msg);
    }
    values[t] = v[t - 1];
  }
  return true;
}

/* ----------------------------------------------------------------------
   material values per atom type: the work function phi [V] (property workFunction, else
   the deprecated keyword work_function) and, with a stiffness correction, the real
   Young's modulus E [Pa] (property youngsModulusOriginal, LIGGGHTS' name for the
   modulus before scaling, else the deprecated keyword youngs_real); both forms: an error
------------------------------------------------------------------------- */

void FixTribocharge::read_type_properties()
{
  std::vector<double> phi(ntypes_ + 1, 0.0), e_real(ntypes_ + 1, 0.0);
  const bool phi_prop = read_type_property("workFunction", "V", false, phi);
  if (phi_prop && phi_keyword_)
    error->fix_error(FLERR, this,
                     "the work function is given twice, by the keyword 'work_function' and by "
                     "'fix property/global workFunction'; drop the keyword");
  if (!phi_prop && !phi_keyword_)
    error->fix_error(FLERR, this,
                     "needs the work function per atom type: 'fix property/global workFunction "
                     "peratomtype phi_1 ... phi_N' (V; or the deprecated keyword "
                     "'work_function')");
  if (phi_prop) phi_type_ = phi;
  if (stiffness_mode_ == STIFF_NONE) return;  // youngsModulusOriginal, if any, is not used
  const bool e_prop = read_type_property("youngsModulusOriginal", "Pa", true, e_real);
  if (e_prop && e_real_keyword_)
    error->fix_error(FLERR, this,
                     "the real Young's modulus is given twice, by the keyword 'youngs_real' and "
                     "by 'fix property/global youngsModulusOriginal'; drop the keyword");
  if (!e_prop && !e_real_keyword_)
    error->fix_error(FLERR, this,
                     "'stiffness_correction impact|quasistatic|hybrid' needs the real Young's "
                     "modulus per atom type: 'fix property/global youngsModulusOriginal "
                     "peratomtype E_1 ... E_N' (Pa; or the deprecated keyword 'youngs_real')");
  if (e_prop) e_real_ = e_real;
}

/* ----------------------------------------------------------------------
   mesh_spin against the meshes: a mesh_spin only on a mesh with a surface velocity
   (FixMeshSurface::surfaceVel: surface_vel or surface_ang_vel), and, where the spin is
   used (rolling renewal, law fresh_area), one for every mesh with a surface velocity;
   a variable W must be equal-style
------------------------------------------------------------------------- */

void FixTribocharge::check_spins()
{
  char msg[512];
  for (int m = 0; m < nmesh_; m++) {
    const char *mid = mesh_ids_[m].c_str();
    Spin &spin = spin_[m];
    if (spin.given && !meshes_[m]->surfaceVel()) {
      std::snprintf(msg, sizeof(msg), "'mesh_spin %s' is given but mesh '%s' has no "
                    "surface_ang_vel; drop the keyword or add 'surface_ang_vel ...' to its fix "
                    "mesh/surface", mid, mid);
      error->fix_error(FLERR, this, msg);
    }
    if (!spin.given && meshes_[m]->surfaceVel() && (renew_ || fresh_)) {
      std::snprintf(msg, sizeof(msg), "mesh '%s' has a surface velocity: give 'mesh_spin %s W "
                    "ax ay az' with the omega and axis of its surface_ang_vel (W = 0 for "
                    "surface_vel); decks before mesh_spin existed: render them again", mid, mid);
      error->fix_error(FLERR, this, msg);
    }
    if (!spin.variable.empty()) {
      std::vector<char> name(spin.variable.begin(), spin.variable.end());
      name.push_back('\0');
      spin.ivar = input->variable->find(&name[0]);
      if (spin.ivar < 0 || !input->variable->equalstyle(spin.ivar)) {
        std::snprintf(msg, sizeof(msg), "'mesh_spin %s v_%s': no equal-style variable '%s'",
                      mid, spin.variable.c_str(), spin.variable.c_str());
        error->fix_error(FLERR, this, msg);
      }
    }
  }
}

/* ----------------------------------------------------------------------
   mesh_rotation against the meshes (wall_travel either): only on a mesh that a
   fix move/mesh moves and that has no mesh_spin; every moving mesh needs one,
   since the wall point w = R_wall(t)^T c needs the wall's frame, which LIGGGHTS
   3.8 keeps private (MeshMoverRotate's axis_, omega_; FixMoveMesh's move_)
------------------------------------------------------------------------- */

void FixTribocharge::check_rotations()
{
  char msg[640];
  wall_frame_.assign(N_QUAT * nmesh_, 0.0);  // zero: the identity (fresh_area_kernel.h)
  for (int m = 0; m < nmesh_; m++) {
    const char *mid = mesh_ids_[m].c_str();
    const bool moving = meshes_[m]->triMesh()->isMoving();
    if (rotation_[m].given && !moving) {
      std::snprintf(msg, sizeof(msg), "'mesh_rotation %s' is given but no fix move/mesh moves "
                    "mesh '%s'; drop the keyword (a static mesh is its own frame)", mid, mid);
      error->fix_error(FLERR, this, msg);
    }
    if (rotation_[m].given && spin_[m].given) {
      std::snprintf(msg, sizeof(msg), "mesh '%s' has both 'mesh_spin' and 'mesh_rotation'; "
                    "give the one of its motion (surface_ang_vel or fix move/mesh rotate)", mid);
      error->fix_error(FLERR, this, msg);
    }
    if (wall_either_ && moving && !rotation_[m].given) {
      std::snprintf(msg, sizeof(msg), "'wall_travel either' needs the frame of mesh '%s', which "
                    "a fix move/mesh moves: give 'mesh_rotation %s W ax ay az' with the angular "
                    "velocity 2 pi/period [rad/s] and axis of its 'rotate origin 0 0 0 axis ...'"
                    " (other mesh motions cannot be framed; use 'wall_travel sphere')", mid, mid);
      error->fix_error(FLERR, this, msg);
    }
  }
}

/* ----------------------------------------------------------------------
   wall_travel either: the frame of every mesh this step, a quaternion (wall to
   space): mesh_rotation W a, the rotation about a by the angle W dt summed over
   the steps (restarted; not W times the simulation time, which LIGGGHTS 3.8 does
   not restart; an offset of the angle is a constant rotation of every wall point,
   which no difference of them sees); mesh_spin
   the co-rotating frame wall_quat_ of the fresh-area body points (restarted);
   else the identity
------------------------------------------------------------------------- */

void FixTribocharge::update_wall_frames()
{
  for (int m = 0; m < nmesh_; m++) {
    double *q = &wall_frame_[N_QUAT * m];
    const Spin &rot = rotation_[m];
    if (rot.given) {
      wall_angle_[m] += rot.omega * update->dt;
      const double *a = rot.axis;
      const double mag = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
      const double half = 0.5 * wall_angle_[m], s = std::sin(half) / mag;
      q[0] = std::cos(half);
      for (int d = 0; d < 3; d++) q[1 + d] = s * a[d];
    } else if (spin_[m].given) {
      std::memcpy(q, &wall_quat_[N_QUAT * m], sizeof(double) * N_QUAT);
    }
  }
}

/* ----------------------------------------------------------------------
   every fix wall/gran runs before this fix (it reads their contacts of the same
   step); a mesh without contact history is warned about once
------------------------------------------------------------------------- */

void FixTribocharge::check_wall_fixes()
{
  const int me_index = modify->find_fix(id);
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
}

/* ----------------------------------------------------------------------
   rolling renewal, rank 0: name the meshes whose wall contacts use omega - Omega_wall
------------------------------------------------------------------------- */

void FixTribocharge::report_surface_spin()
{
  char msg[512];
  for (int m = 0; m < nmesh_; m++) {
    const Spin &spin = spin_[m];
    if (!spin.given) continue;
    char rate[256];
    if (!spin.variable.empty()) std::snprintf(rate, sizeof(rate), "v_%s", spin.variable.c_str());
    else std::snprintf(rate, sizeof(rate), "%g", spin.omega);
    std::snprintf(msg, sizeof(msg),
                  "fix tribocharge: mesh '%s' has surface_ang_vel (axis %g %g %g, omega %s "
                  "rad/s): rolling renewal counts its wall contacts with omega - Omega_wall",
                  mesh_ids_[m].c_str(), spin.axis[0], spin.axis[1], spin.axis[2], rate);
    error->message(FLERR, msg);
  }
}

/* ----------------------------------------------------------------------
   contact-area correction for reduced stiffness (docs/model.md): the factor
   tables per pair of types and per (mesh, type); hybrid and law fresh_area keep
   both the impact and the quasi-static table
------------------------------------------------------------------------- */

void FixTribocharge::build_area_factors()
{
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
  if (stiffness_mode_ == STIFF_NONE) return;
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
  check_asp_tables();
  comm->forward_comm_fix(this);
  reduced_valid_ = false;
  cand_ncalls_ = -1;  // choose the pair loops' candidates again
  tri_index_mesh_ = -1;  // and index the wall triangles again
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
    if (wall_either_) update_wall_frames();
  }
  comm->forward_comm_fix(this);  // ghost charges as of the start of this step
  transfers_.clear();
  renewal_.dt = update->dt;

  if (fresh_) {
    pair_contacts_fresh();
    end_pair_contacts();
    for (int m = 0; m < nmesh_; m++) wall_contacts<false, true>(m);
  } else if (renew_) {
    update_wall_spin();
    pair_contacts<true>();
    end_pair_contacts();
    for (int m = 0; m < nmesh_; m++) wall_contacts<true, false>(m);
  } else {
    pair_contacts<false>();
    end_pair_contacts();
    for (int m = 0; m < nmesh_; m++) wall_contacts<false, false>(m);
  }

  // every transfer of this step used the charges of its start; apply them now
  for (size_t k = 0; k < transfers_.size(); k++)
    state_[transfers_[k].first][COL_Q] += transfers_[k].second;
  reduced_valid_ = false;
}

/* ----------------------------------------------------------------------
   Omega_wall of every mesh [rad/s] (rolling renewal, law fresh_area): W a/|a| of its
   mesh_spin as of this step (a variable W evaluated now, as FixMeshSurface does in
   pre_force), else 0
------------------------------------------------------------------------- */

void FixTribocharge::update_wall_spin()
{
  wall_spin_.assign(3 * nmesh_, 0.0);
  for (int m = 0; m < nmesh_; m++) {
    const Spin &spin = spin_[m];
    if (!spin.given) continue;
    double om = spin.omega;
    if (spin.ivar >= 0) {
      modify->clearstep_compute();
      om = input->variable->compute_equal(spin.ivar);
      modify->addstep_compute(update->ntimestep + 1);
    }
    const double *a = spin.axis;
    const double mag = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (int d = 0; d < 3; d++) wall_spin_[3 * m + d] = om * (a[d] / mag);
  }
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

/* ----------------------------------------------------------------------
   the pair slot of local sphere s for partner tag_o, the one partner search of
   both laws: found, or a new one (collision law: S_m = 0 and the renewal state
   cleared; fresh_area: an episode in its initial state, reusing a closed one when
   all MAXPARTNER slots are taken); marked as in contact this step
------------------------------------------------------------------------- */

template <bool FRESH>
inline int FixTribocharge::pair_slot(int s, double tag_o, int &hint)
{
  double *row = state_[s];
  int *flags = flags_[s];
  int np = flags[0] & 0xff;
  const int stride = FRESH ? fa::STATE_SIZE : PAIR_SLOT;
  const int at = FRESH ? fa::PARTNER : 0;
  double *first = row + (FRESH ? col_fresh_pair_ : col_partner_);
  // the slot of this candidate pair at the last step, if it still holds the partner (a
  // partner has one slot, so this is what the search would find)
  int k = hint >= 0 && hint < np && first[stride * hint + at] == tag_o
            ? hint
            : ct::find_partner(first, np, stride, at, tag_o);
  hint = k;
  if (__builtin_expect(k == np, 0)) {
    if (np < MAXPARTNER) {
      np++;
    } else {
      // fresh_area: every slot is taken, reuse a closed episode (its partner is near but not
      // touching); the collision law keeps only touching partners
      if (FRESH)
        for (k = 0; k < np; k++)
          if (first[stride * k + fa::OPEN] != 1.0) break;
      if (k == np) {
        char msg[256];
        std::snprintf(msg, sizeof(msg), "atom %d touches more than %d spheres at once",
                      atom->tag[s], MAXPARTNER);
        error_one(FLERR, msg);
      }
    }
    double *slot = first + stride * k;
    if (FRESH) {
      fa::fresh_area_init(slot);
    } else {
      slot[0] = tag_o;
      slot[1] = 0.0;
      if (renew_) ct::renew_clear(row + col_pair_renew_ + N_RENEW * k);
    }
    row[col_npartner_] = np;
    flags[0] = (flags[0] & ~0xff) | np;
  }
  flags[1] |= 1 << k;
  hint = k;
  if (FRESH) kept_epoch_[static_cast<size_t>(s) * MAXPARTNER + k] = 0;  // touched: not closed
  return k;
}

/* ----------------------------------------------------------------------
   candidate pairs of the pair loops: per entry ii of pair gran's list, the
   neighbours j (in list order) that are group members (unless `all`), of another
   body, and whose centre lay within r_i + r_j + margin of i's when the candidates
   were chosen.  Rechosen when the list is rebuilt, the atom count changes, or an
   atom (owned or ghost) has moved by more than margin / 4 since: a pair left out
   was >= margin from touching and each sphere moved < margin / 4, so it still does
   not touch (|d| >= d0 - 2 max|dx| > r_i + r_j).  The touching pairs, their
   order and their arithmetic are those of a scan of the whole list.
------------------------------------------------------------------------- */

void FixTribocharge::update_candidates(NeighList *list, bool all)
{
  const int nall = atom->nlocal + atom->nghost;
  const double *x0 = atom->x[0];  // x[j] = x[0] + 3 j (memory->create: one block)
  bool rebuild = neighbor->ncalls != cand_ncalls_ || list != cand_list_ ||
                 list->inum != cand_inum_ || nall != cand_nall_ || x0 != cand_xptr_;
  if (!rebuild) {
    const double lim = 0.25 * cand_margin_;
    const double lim2 = lim * lim;
    const double *xr = &cand_x_[0];
    double worst = 0.0;
    for (int k = 0; k < 3 * nall; k += 3) {
      const double dx = x0[k] - xr[k], dy = x0[k + 1] - xr[k + 1], dz = x0[k + 2] - xr[k + 2];
      const double d2 = dx * dx + dy * dy + dz * dz;
      worst = d2 > worst ? d2 : worst;
    }
    rebuild = !(worst < lim2);
  }
  cand_step_ = update->ntimestep;
  if (!rebuild) return;
  cand_ncalls_ = neighbor->ncalls;
  cand_list_ = list;
  cand_inum_ = list->inum;
  cand_nall_ = nall;
  cand_xptr_ = x0;
  cand_margin_ = CANDIDATE_MARGIN * neighbor->skin;
  cand_x_.assign(x0, x0 + 3 * nall);
  cand_first_.resize(list->inum + 1);
  cand_j_.clear();
  const double *radius = atom->radius;
  const int *mask = atom->mask;
  for (int ii = 0; ii < list->inum; ii++) {
    cand_first_[ii] = static_cast<int>(cand_j_.size());
    const int i = list->ilist[ii];
    if (!all && !(mask[i] & groupbit)) continue;
    const int body_i = fix_ms_ ? fix_ms_->belongs_to(i) : -1;
    const int jnum = list->numneigh[i];
    const int *jlist = list->firstneigh[i];
    const double xi = x0[3 * i], yi = x0[3 * i + 1], zi = x0[3 * i + 2], ri = radius[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      if (!all && !(mask[j] & groupbit)) continue;
      if (fix_ms_ && body_i >= 0 && fix_ms_->belongs_to(j) == body_i) continue;
      const double *xj = x0 + 3 * j;
      const double dx = xi - xj[0], dy = yi - xj[1], dz = zi - xj[2];
      const double reach = ri + radius[j] + cand_margin_;
      if (dx * dx + dy * dy + dz * dz < reach * reach) cand_j_.push_back(j);
    }
  }
  cand_first_[list->inum] = static_cast<int>(cand_j_.size());
  cand_slot_.assign(2 * cand_j_.size(), -1);
  if (++cand_epoch_ <= 0) cand_epoch_ = 1;
  if (fresh_) kept_epoch_.assign(static_cast<size_t>(atom->nlocal) * MAXPARTNER, 0);
}

/* ----------------------------------------------------------------------
   the touching candidate pairs of this step: per list entry ii (local atom i),
   in list order, the candidates whose sphere overlaps i's (rsq < (r_i + r_j)^2),
   into touch_i_, touch_j_, touch_c_ (candidate index) and touch_rsq_ [m^2];
   returns their number.  Written without a branch on the overlap
   (unpredictable), which the pair loops took for most of their time; collected
   for the whole step first so that the pair steps can fetch rows well ahead
------------------------------------------------------------------------- */

int FixTribocharge::touching_pairs(NeighList *list)
{
  const int ncand = static_cast<int>(cand_j_.size());
  if (static_cast<int>(touch_j_.size()) < ncand) {
    touch_i_.resize(ncand);
    touch_j_.resize(ncand);
    touch_c_.resize(ncand);
    touch_rsq_.resize(ncand);
  }
  if (ncand == 0) return 0;
  const double *x0 = atom->x[0];
  const double *radius = atom->radius;
  const int *cj = &cand_j_[0];
  int *ti = &touch_i_[0];
  int *tj = &touch_j_[0];
  int *tc = &touch_c_[0];
  double *tr = &touch_rsq_[0];
  int n = 0;
  for (int ii = 0; ii < list->inum; ii++) {
    const int c0 = cand_first_[ii], c1 = cand_first_[ii + 1];
    if (c0 == c1) continue;
    const int i = list->ilist[ii];
    const double xi = x0[3 * i], yi = x0[3 * i + 1], zi = x0[3 * i + 2], ri = radius[i];
    for (int c = c0; c < c1; c++) {
      const int j = cj[c];
      const double *xj = x0 + 3 * j;
      const double dx = xi - xj[0];
      const double dy = yi - xj[1];
      const double dz = zi - xj[2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double radsum = ri + radius[j];
      ti[n] = i;
      tj[n] = j;
      tc[n] = c;
      tr[n] = rsq;
      n += rsq < radsum * radsum;
    }
  }
  return n;
}

/* ----------------------------------------------------------------------
   start loading what the step of touching pair p reads from the long per-atom
   rows: both spheres' charges (and quaternions), and at each local sphere the
   pair slot it held last step (cand_slot_; fresh_area: its episode state and
   kept mark; rolling renewal: its renewal state), so that the pair loops,
   fetching PAIR_PREFETCH pairs ahead, do not wait on each row in turn
------------------------------------------------------------------------- */

inline void FixTribocharge::prefetch_pair(int p)
{
  const int nlocal = atom->nlocal;
  const int *hint = &cand_slot_[2 * touch_c_[p]];
  for (int side = 0; side < 2; side++) {
    const int s = side == 0 ? touch_i_[p] : touch_j_[p];
    const double *row = state_[s];
    __builtin_prefetch(row);
    if (fresh_) __builtin_prefetch(quat(s));
    const int k = hint[side];
    if (s >= nlocal || k < 0 || k >= MAXPARTNER) continue;  // a ghost, or no slot yet
    if (fresh_) {
      const double *st = row + col_fresh_pair_ + fa::STATE_SIZE * k;
      __builtin_prefetch(st);
      __builtin_prefetch(st + 8);
      __builtin_prefetch(st + fa::STATE_SIZE - 1);
      __builtin_prefetch(&kept_epoch_[static_cast<size_t>(s) * MAXPARTNER + k]);
    } else {
      __builtin_prefetch(row + col_partner_ + PAIR_SLOT * k);
      if (renew_) {
        const double *rs = row + col_pair_renew_ + N_RENEW * k;
        __builtin_prefetch(rs);
        __builtin_prefetch(rs + N_RENEW - 1);
      }
    }
  }
}

/* ----------------------------------------------------------------------
   remove pair slot k of local sphere i (of np, both laws): the last slot
   (already examined) moves into it, with its seen bit
------------------------------------------------------------------------- */

void FixTribocharge::drop_pair_slot(int i, int k, int &np, unsigned int &seen)
{
  double *row = state_[i];
  const int last = np - 1;
  if (fresh_) {
    double *st = row + col_fresh_pair_ + fa::STATE_SIZE * k;
    double *lt = row + col_fresh_pair_ + fa::STATE_SIZE * last;
    if (lt != st) std::memcpy(st, lt, sizeof(double) * fa::STATE_SIZE);
    std::fill(lt, lt + fa::STATE_SIZE, 0.0);
    if (kept_valid_) {  // the mark moves with the episode
      int *kept = &kept_epoch_[static_cast<size_t>(i) * MAXPARTNER];
      kept[k] = kept[last];
      kept[last] = 0;
    }
  } else {
    double *slot = row + col_partner_ + PAIR_SLOT * k;
    double *ls = row + col_partner_ + PAIR_SLOT * last;
    slot[0] = ls[0];
    slot[1] = ls[1];
    ls[0] = ls[1] = 0.0;
    if (renew_) {
      double *rs = row + col_pair_renew_ + N_RENEW * k;
      double *rl = row + col_pair_renew_ + N_RENEW * last;
      for (int c = 0; c < N_RENEW; c++) {
        rs[c] = rl[c];
        rl[c] = 0.0;
      }
    }
  }
  if ((seen >> last) & 1u) seen |= 1u << k;
  else seen &= ~(1u << k);
  seen &= ~(1u << last);
  np--;
}

/* ----------------------------------------------------------------------
   collision law, one side of a touching pair: local sphere s with sphere o
   (local or ghost) and area S [m^2] (hybrid: uncorrected).  RENEW: n the unit
   normal from sphere lo to sphere hi (s and o ordered by tag), NULL if
   undefined (coincident centres); a renewal transfers at once
   (contact_state.h: contact_touch).  Inlined into the pair loop, which then overlaps
   the pair's two sides (measured: about 0.5 points of the step with rolling renewal)
------------------------------------------------------------------------- */

template <bool RENEW>
__attribute__((always_inline)) inline void FixTribocharge::collision_pair_side(
  int s, int o, double area, const double *n, int lo, int hi, int &hint)
{
  const double tag_o = static_cast<double>(atom->tag[o]);
  const int k = pair_slot<false>(s, tag_o, hint);
  double *row = state_[s];
  double &s_max = row[col_partner_ + PAIR_SLOT * k + 1];
  if (!RENEW) {
    if (area > s_max) s_max = area;
    return;
  }
  const int ts = atom->type[s], to = atom->type[o];
  // hybrid: the enduring contact's length and its renewal transfer use the quasi-static area
  const double f_qs = hybrid_ ? pair_fqs_[ts * (ntypes_ + 1) + to] : 1.0;
  const ct::Roller a = {atom->radius[lo], atom->omega[lo]};
  const ct::Roller b = {atom->radius[hi], atom->omega[hi]};
  const ct::Touch t = ct::contact_touch(s_max, row + col_pair_renew_ + N_RENEW * k, area, f_qs,
                                        n, a, &b, renewal_);
  if (!t.renewed) return;
  const ct::Transfer tr = ct::pair_collision(law_, row[COL_Q], asp(s), phi_type_[ts],
                                             state_[o][COL_Q], asp(o), phi_type_[to], t.area);
  transfers_.push_back(std::make_pair(s, tr.dq));
  row[COL_NPAIR] += 1.0;
  n_pair_part_ += 1.0;
  n_pair_renew_part_ += 1.0;
  tally_gain(tr.gain, ct::counts_pair(atom->tag[s], tag_o));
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
  int *tag = atom->tag;
  const int n1 = ntypes_ + 1;

  update_candidates(list, all);
  // candidates: group members of other bodies near i (primary spheres of one body never
  // exchange charge)
  const int npairs = touching_pairs(list);
  for (int p = 0; p < npairs; p++) {
    if (p + PAIR_PREFETCH < npairs) prefetch_pair(p + PAIR_PREFETCH);
    const int i = touch_i_[p], j = touch_j_[p];
    const double rsq = touch_rsq_[p];
    const double radsum = radius[i] + radius[j];
    int *hint = &cand_slot_[2 * touch_c_[p]];  // the pair's slots at i and at j
    const double overlap = radsum - std::sqrt(rsq);
    const double factor = uniform_pair_factor_ > 0.0 ? uniform_pair_factor_
                                                     : pair_factor_[type[i] * n1 + type[j]];
    const double area =
      tk::hertz_area(tk::effective_radius(radius[i], radius[j]), overlap) * factor;
    if (!RENEW) {
      if (i < nlocal) collision_pair_side<false>(i, j, area, NULL, i, j, hint[0]);
      if (j < nlocal) collision_pair_side<false>(j, i, area, NULL, j, i, hint[1]);
    } else {
      // one orientation on every rank: from the lower to the higher tag (bit-identical
      // normals, so both owners of a pair take the same renewal decisions)
      const int lo = tag[i] < tag[j] ? i : j, hi = tag[i] < tag[j] ? j : i;
      const double dist = std::sqrt(rsq);
      // coincident centres define no normal: the pair makes no rolling update this step
      const double n[3] = {(x[hi][0] - x[lo][0]) / dist, (x[hi][1] - x[lo][1]) / dist,
                           (x[hi][2] - x[lo][2]) / dist};
      const double *nv = dist > 0.0 ? n : NULL;
      if (i < nlocal) collision_pair_side<true>(i, j, area, nv, lo, hi, hint[0]);
      if (j < nlocal) collision_pair_side<true>(j, i, area, nv, lo, hi, hint[1]);
    }
  }
}

/* ----------------------------------------------------------------------
   pair slots not seen this step.  Collision law: the collision has separated,
   transfer once with the charges of the start of the step (contact_separate) and
   drop the slot.  law fresh_area: the episode is closed, and dropped once the pair
   has left the neighbour list's reach (centres farther apart than r_i + r_j +
   skin, or the partner not on this rank)
------------------------------------------------------------------------- */

void FixTribocharge::end_pair_contacts()
{
  const int nlocal = atom->nlocal;
  double **x = atom->x;
  double *radius = atom->radius;
  int *type = atom->type;
  const double skin = neighbor->skin;
  const int n1 = ntypes_ + 1;
  // law fresh_area: a closed episode found at least one candidate margin inside its reach
  // stays closed and kept until it is touched again or the candidates are chosen again
  // (each sphere moves < margin / 4 from where they were chosen, so the distance changes by
  // < margin): marked with the candidates' epoch, it is skipped
  kept_valid_ = fresh_ && cand_step_ == update->ntimestep &&
                kept_epoch_.size() == static_cast<size_t>(nlocal) * MAXPARTNER;
  const double sure = skin - KEPT_SAFETY * cand_margin_;  // reach - this: kept for the epoch
  for (int i = 0; i < nlocal; i++) {
    int np = flags_[i][0] & 0xff;
    if (np == 0) continue;
    unsigned int seen = static_cast<unsigned int>(flags_[i][1]);
    if (seen == (1u << np) - 1u) continue;  // all still in contact
    double *row = state_[i];
    int *kept = kept_valid_ ? &kept_epoch_[static_cast<size_t>(i) * MAXPARTNER] : NULL;
    const int np_before = np;
    for (int k = np - 1; k >= 0; k--) {
      if ((seen >> k) & 1u) continue;  // still in contact
      if (fresh_) {
        if (kept && kept[k] == cand_epoch_) continue;  // closed, kept (as found before)
        double *st = row + col_fresh_pair_ + fa::STATE_SIZE * k;
        fa::fresh_area_close(st);
        const int j = atom->map(static_cast<int>(st[fa::PARTNER]));
        if (j >= 0) {
          const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1], dz = x[i][2] - x[j][2];
          const double reach = radius[i] + radius[j] + skin;
          const double d2 = dx * dx + dy * dy + dz * dz;
          if (d2 <= reach * reach) {  // kept
            const double in = radius[i] + radius[j] + sure;
            if (kept && sure > 0.0 && d2 <= in * in) kept[k] = cand_epoch_;
            continue;
          }
        }
      } else {
        double *slot = row + col_partner_ + PAIR_SLOT * k;
        const double tag_j = slot[0];
        const int j = atom->map(static_cast<int>(tag_j));
        if (j >= 0) {
          const int ti = type[i], tj = type[j], t = ti * n1 + tj;
          double *rs = renew_ ? row + col_pair_renew_ + N_RENEW * k : NULL;
          // hybrid: impact factor for a plain collision, quasi-static after a renewal
          const double area =
            ct::contact_separate(slot[1], rs, hybrid_, hybrid_ ? pair_fimp_[t] : 1.0,
                                 hybrid_ ? pair_fqs_[t] : 1.0);
          const ct::Transfer tr = ct::pair_collision(law_, row[COL_Q], asp(i), phi_type_[ti],
                                                     state_[j][COL_Q], asp(j), phi_type_[tj],
                                                     area);
          transfers_.push_back(std::make_pair(i, tr.dq));
          row[COL_NPAIR] += 1.0;
          n_pair_part_ += 1.0;
          tally_gain(tr.gain, ct::counts_pair(atom->tag[i], tag_j));
        } else {
          n_lost_part_ += 1.0;  // partner deleted or out of reach: no transfer
        }
      }
      drop_pair_slot(i, k, np, seen);
    }
    if (np == np_before) continue;  // nothing dropped (closed episodes kept): rows untouched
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
  const ct::Transfer tr =
    ct::wall_collision(law_, row[COL_Q], asp(i), phi_mesh_[m] - phi_type_[ti], area);
  transfers_.push_back(std::make_pair(i, tr.dq));
  wall_charge_part_[m] -= tr.dq;
  row[COL_NWALL] += 1.0;
  row[COL_LAST_AREA] = area;
  row[COL_LAST_OVERLAP] = row[col_wall_overlap_ + m];
  n_wall_part_ += 1.0;
  tally_gain(tr.gain, true);
}

namespace {
// cos 30 deg: two touched facets of one mesh whose unit vectors (sphere centre to the closest
// point) are further apart than this are a corner within the mesh (warn_corners)
const double CORNER_COS = 0.86602540378443865;

// whether the unit vector d/|d| is more than 30 degrees from the unit vector u
inline bool apart(const double *d, double dlen, const double *u)
{
  return d[0] * u[0] + d[1] * u[1] + d[2] * u[2] < CORNER_COS * dlen;
}
}  // namespace

/* ----------------------------------------------------------------------
   sphere-wall contacts with mesh m: per local sphere the largest overlap over
   the touched facets and (RENEW, FRESH) the overlap-weighted sum of the unit
   vectors from the sphere centre to the facets' closest points, then one step of
   the sphere's contact with the mesh (collision_wall or fresh_wall)
------------------------------------------------------------------------- */

template <bool RENEW, bool FRESH>
void FixTribocharge::wall_contacts(int m)
{
  const int nlocal = atom->nlocal;
  int *mask = atom->mask;
  FixContactHistoryMesh *hist = meshes_[m]->contactHistory();
  if (hist == NULL) scan_wall_triangles<RENEW || FRESH>(m);
  else index_wall_triangles(m);

  const int bit = 1 << (8 + m);
  const bool all = igroup == 0;
  for (int i = 0; i < nlocal; i++) {
    double overlap = 0.0;
    double nsum[3] = {0.0, 0.0, 0.0};
    double wsum = 0.0;  // sum of the overlaps of the touched facets [m] (normals)
    bool corner = false;  // touched facets more than 30 degrees apart (diagnostic only)
    if (hist) {
      if (hist->n_partner(i) == 0 && !(flags_[i][0] & bit)) continue;  // the common case
      if (!all && !(mask[i] & groupbit)) continue;
      wall_touch_from_history<RENEW || FRESH>(i, m, overlap, nsum, wsum, corner);
    } else {
      if (!all && !(mask[i] & groupbit)) continue;
      overlap = wall_overlap_[i];
      if (RENEW || FRESH) {
        for (int d = 0; d < 3; d++) nsum[d] = wall_normal_[4 * i + d];
        wsum = wall_normal_[4 * i + 3];
        corner = wall_corner_[i] != 0;
      }
    }
    if ((RENEW || FRESH) && corner) corner_steps_[m] += 1.0;
    if (FRESH) fresh_wall(i, m, overlap, nsum, wsum);
    else collision_wall<RENEW>(i, m, overlap, nsum, wsum);
  }
}

/* ----------------------------------------------------------------------
   mesh m without contact history: visit every triangle's neighbour atoms, into
   wall_overlap_ (largest overlap per local atom) and, NORMALS, wall_normal_
------------------------------------------------------------------------- */

template <bool NORMALS>
void FixTribocharge::scan_wall_triangles(int m)
{
  const int nlocal = atom->nlocal;
  double **x = atom->x;
  double *radius = atom->radius;
  int *mask = atom->mask;
  TriMesh *mesh = meshes_[m]->triMesh();
  double delta[3], bary[3];
  int barysign = 0;
  wall_overlap_.assign(nlocal, 0.0);
  if (NORMALS) {
    wall_normal_.assign(4 * nlocal, 0.0);
    wall_first_.assign(3 * nlocal, 0.0);
    wall_corner_.assign(nlocal, 0);
  }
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
      if (NORMALS && dn < 0.0) {
        const double dlen = std::sqrt(delta[0] * delta[0] + delta[1] * delta[1] +
                                      delta[2] * delta[2]);
        const double w = -dn / dlen;
        double *u0 = &wall_first_[3 * i];
        if (wall_normal_[4 * i + 3] == 0.0) {
          for (int d = 0; d < 3; d++) u0[d] = delta[d] / dlen;
        } else if (apart(delta, dlen, u0)) {
          wall_corner_[i] = 1;
        }
        for (int d = 0; d < 3; d++) wall_normal_[4 * i + d] += w * delta[d];
        wall_normal_[4 * i + 3] += -dn;  // the sum of the weights (overlaps) [m]
      }
    }
  }
}

/* ----------------------------------------------------------------------
   mesh m with contact history: triangle id -> local index; O(triangles), much
   cheaper than TrackingMesh::map's tree look-up per contact.  Kept while the
   same mesh is indexed again with the same triangle count and no neighbour list
   build in between (a parallel mesh exchanges and re-orders its triangles only
   at re-neighbouring; a moving mesh moves nodes, not ids)
------------------------------------------------------------------------- */

void FixTribocharge::index_wall_triangles(int m)
{
  TriMesh *mesh = meshes_[m]->triMesh();
  const int ntri = mesh->sizeLocal() + mesh->sizeGhost();
  if (tri_index_mesh_ == m && tri_index_ncalls_ == neighbor->ncalls &&
      tri_index_ntri_ == ntri && tri_index_ptr_ == mesh)
    return;
  tri_index_mesh_ = m;
  tri_index_ncalls_ = neighbor->ncalls;
  tri_index_ntri_ = ntri;
  tri_index_ptr_ = mesh;
  std::fill(tri_index_.begin(), tri_index_.end(), -1);
  for (int itri = 0; itri < ntri; itri++) {
    const int id = mesh->id(itri);
    if (id >= static_cast<int>(tri_index_.size())) tri_index_.resize(id + 1, -1);
    if (id >= 0 && tri_index_[id] < 0) tri_index_[id] = itri;
  }
}

/* ----------------------------------------------------------------------
   local sphere i and mesh m with contact history: the largest overlap over the
   triangles it already touches (fix wall/gran ran before us) and, NORMALS, the
   overlap-weighted sum of the unit vectors to their closest points
------------------------------------------------------------------------- */

template <bool NORMALS>
void FixTribocharge::wall_touch_from_history(int i, int m, double &overlap, double *nsum,
                                             double &wsum, bool &corner)
{
  FixContactHistoryMesh *hist = meshes_[m]->contactHistory();
  const int npart = hist->n_partner(i);
  if (npart <= 0) return;
  TriMesh *mesh = meshes_[m]->triMesh();
  const int ntri_ids = static_cast<int>(tri_index_.size());
  double delta[3], bary[3];
  double u0[3] = {0.0, 0.0, 0.0};  // the first touched facet's unit vector (corner check)
  int barysign = 0;
  const int nn = hist->nneighs(i);
  for (int k = 0, found = 0; k < nn && found < npart; k++) {
    const int id_tri = hist->partner(i, k);
    if (id_tri < 0) continue;
    found++;
    const int itri = id_tri < ntri_ids ? tri_index_[id_tri] : -1;
    if (itri < 0) continue;
    const double dn = mesh->resolveTriSphereContactBary(i, itri, atom->radius[i], atom->x[i],
                                                         delta, bary, barysign, true);
    if (dn < 0.0 && -dn > overlap) overlap = -dn;
    if (NORMALS && dn < 0.0) {
      const double dlen = std::sqrt(delta[0] * delta[0] + delta[1] * delta[1] +
                                    delta[2] * delta[2]);
      const double w = -dn / dlen;
      if (wsum == 0.0) {
        for (int d = 0; d < 3; d++) u0[d] = delta[d] / dlen;
      } else if (apart(delta, dlen, u0)) {
        corner = true;
      }
      for (int d = 0; d < 3; d++) nsum[d] += w * delta[d];
      wsum += -dn;
    }
  }
}

/* ----------------------------------------------------------------------
   collision law, local sphere i and mesh m: one collision state per sphere and
   mesh, the largest area over touched facets and over time (contact_state.h).
   RENEW: the rolled length, with the mean normal of nsum (contact::mean_normal)
   and omega relative to the mesh's surface rotation
------------------------------------------------------------------------- */

template <bool RENEW>
void FixTribocharge::collision_wall(int i, int m, double overlap, const double *nsum,
                                    double wsum)
{
  double *row = state_[i];
  const int bit = 1 << (8 + m);
  const int t = m * (ntypes_ + 1) + atom->type[i];
  double *rs = RENEW ? row + col_wall_renew_ + N_RENEW * m : NULL;
  double &s_max = row[col_wall_area_ + m];
  if (overlap > 0.0) {
    flags_[i][0] |= bit;
    const double area = tk::hertz_area(atom->radius[i], overlap) * wall_factor_[t];
    if (overlap > row[col_wall_overlap_ + m]) row[col_wall_overlap_ + m] = overlap;
    double n[3];
    const bool has_n = RENEW && ct::mean_normal(nsum, wsum, n);
    // spin relative to the wall's surface rotation (the surface-wall rule; 0 for most meshes)
    double rel[3] = {0.0, 0.0, 0.0};
    if (RENEW) {
      const double *wi = atom->omega[i], *ws = &wall_spin_[3 * m];
      for (int d = 0; d < 3; d++) rel[d] = wi[d] - ws[d];
    }
    // hybrid: the enduring contact's length and its renewal transfer use the quasi-static area
    const double f_qs = hybrid_ ? wall_fqs_[t] : 1.0;
    const ct::Roller a = {atom->radius[i], rel};
    const ct::Touch tc = ct::contact_touch(s_max, rs, area, f_qs, has_n ? n : NULL, a, NULL,
                                           renewal_);
    if (tc.renewed) {
      wall_transfer_now(i, m, tc.area);
      n_wall_renew_part_ += 1.0;
      row[col_wall_overlap_ + m] = overlap;
    }
  } else if (s_max > 0.0) {
    // hybrid: impact factor for a plain collision, quasi-static after a renewal
    const double s_m = ct::contact_separate(s_max, rs, hybrid_, hybrid_ ? wall_fimp_[t] : 1.0,
                                            hybrid_ ? wall_fqs_[t] : 1.0);
    wall_transfer_now(i, m, s_m);
    row[col_wall_overlap_ + m] = 0.0;
    flags_[i][0] &= ~bit;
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
  // the primary spheres of one body share omega and, integrated alike from the same start,
  // their quaternion: a sphere whose q and omega equal (bit for bit) those of the first
  // sphere of its body this step takes that sphere's result (the same operations on the
  // same operands); quat_pre_ holds per first sphere q and omega before the step, its index
  const int ntag = fix_ms_ ? fix_ms_->data().tag_max_body() + 1 : 0;
  if (static_cast<int>(quat_seen_.size()) < ntag) {
    quat_seen_.resize(ntag, 0);
    quat_lead_.resize(ntag, 0);
  }
  if (++quat_pass_ <= 0) {  // wrapped: forget all marks
    std::fill(quat_seen_.begin(), quat_seen_.end(), 0);
    quat_pass_ = 1;
  }
  quat_pre_.resize(8 * static_cast<size_t>(atom->nlocal));
  int nlead = 0;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    double *q = quat(i);
    const double *w = omega[i];
    const int b = fix_ms_ ? fix_ms_->belongs_to(i) : -1;
    if (b >= 0 && b < ntag) {
      if (quat_seen_[b] == quat_pass_) {
        const double *pre = &quat_pre_[8 * quat_lead_[b]];
        if (std::memcmp(q, pre, sizeof(double) * N_QUAT) == 0 &&
            std::memcmp(w, pre + N_QUAT, sizeof(double) * 3) == 0) {
          std::memcpy(q, quat(static_cast<int>(pre[7])), sizeof(double) * N_QUAT);
          continue;
        }
      } else {
        quat_seen_[b] = quat_pass_;
        quat_lead_[b] = nlead;
        double *pre = &quat_pre_[8 * nlead++];
        std::memcpy(pre, q, sizeof(double) * N_QUAT);
        std::memcpy(pre + N_QUAT, w, sizeof(double) * 3);
        pre[7] = i;
      }
    }
    fa::quat_integrate(q, w, dt);
  }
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
  double *radius = atom->radius;
  int *type = atom->type;
  const int n1 = ntypes_ + 1;
  update_candidates(list, all);
  const int npairs = touching_pairs(list);  // group members of other bodies
  for (int p = 0; p < npairs; p++) {
    if (p + PAIR_PREFETCH < npairs) prefetch_pair(p + PAIR_PREFETCH);
    const int i = touch_i_[p], j = touch_j_[p];
    const double rsq = touch_rsq_[p];
    const double radsum = radius[i] + radius[j];
    if (rsq == 0.0) continue;  // coincident centres: no normal
    int *hint = &cand_slot_[2 * touch_c_[p]];  // the pair's slots at i and at j
    const double dist = std::sqrt(rsq);
    const double overlap = radsum - dist;
    const double rstar = tk::effective_radius(radius[i], radius[j]);
    const int t = type[i] * n1 + type[j];
    // contact_radius: rho* = rho_i rho_j/(rho_i + rho_j) in place of R* (1: not given)
    const double f =
      radius_factor(tk::effective_radius(contact_rho(i), contact_rho(j)), rstar);
    const double area = tk::hertz_area(rstar, overlap) * pair_fimp_[t] * (f * f);
    const double a = std::sqrt(rstar * overlap * pair_fqs_[t]) * f;
    // what both sides of the pair read alike, computed once: the contact points rho n in
    // each sphere's body frame (n from its centre towards the other) and A_sp
    double p_i[3], p_j[3];
    pair_points(i, j, dist, p_i, p_j);
    const double a_i = asp(i), a_j = asp(j);
    const double inv_asp = 1.0 / a_i + 1.0 / a_j;  // of the gain (pair_gain) [m^-2]
    // dV_i with the charges at the start of the step [V]; dV_j = -dV_i exactly unless 0
    // (tribocharge_kernel.h: pair_transfer; a zero is recomputed, keeping its sign)
    const double dv_i = tk::pair_transfer(state_[i][COL_Q], a_i, phi_type_[type[i]],
                                          state_[j][COL_Q], a_j, phi_type_[type[j]], 1.0,
                                          1.0, law_.gap_pair);
    if (i < nlocal) fresh_pair_side(i, j, area, a, p_i, p_j, inv_asp, dv_i, hint[0]);
    if (j < nlocal) {
      const double dv_j =
        dv_i != 0.0 ? -dv_i
                    : tk::pair_transfer(state_[j][COL_Q], a_j, phi_type_[type[j]],
                                        state_[i][COL_Q], a_i, phi_type_[type[i]], 1.0, 1.0,
                                        law_.gap_pair);
      fresh_pair_side(j, i, area, a, p_j, p_i, inv_asp, dv_j, hint[1]);
    }
  }
}

/* ----------------------------------------------------------------------
   law fresh_area, touching pair i, j at centre distance dist [m]: the contact
   point rho n of each sphere in its body frame [m] (rho = R without
   contact_radius), n the unit vector from its centre towards the other's:
   n_ji = -n_ij, which is the quotient (x_i - x_j) / dist bit for bit (negation is
   exact) but for a zero difference, whose quotient is +0
------------------------------------------------------------------------- */

inline void FixTribocharge::pair_points(int i, int j, double dist, double *p_i, double *p_j)
{
  const double *xi = atom->x[i], *xj = atom->x[j];
  const double n_ij[3] = {(xj[0] - xi[0]) / dist, (xj[1] - xi[1]) / dist,
                          (xj[2] - xi[2]) / dist};
  const double n_ji[3] = {xi[0] == xj[0] ? 0.0 : -n_ij[0], xi[1] == xj[1] ? 0.0 : -n_ij[1],
                          xi[2] == xj[2] ? 0.0 : -n_ij[2]};
  fa::body_point(quat(i), contact_rho(i), n_ij, p_i);
  fa::body_point(quat(j), contact_rho(j), n_ji, p_j);
}

/* ----------------------------------------------------------------------
   one step of the episode of local sphere s with sphere o (local or ghost):
   p_s, p_o the contact points in each sphere's body frame (pair_points), inv_asp
   = 1/A_s + 1/A_o [m^-2], dv = dV_s with the charges at the start of the step [V];
   dq_s = k_s (dS_grow dV_run + dS_travel dV_s) (fresh_area_kernel.h)
------------------------------------------------------------------------- */

void FixTribocharge::fresh_pair_side(int s, int o, double area, double a, const double *p_s,
                                     const double *p_o, double inv_asp, double dv, int &hint)
{
  const double tag_o = static_cast<double>(atom->tag[o]);
  double *row = state_[s];
  double *st = row + col_fresh_pair_ + fa::STATE_SIZE * pair_slot<true>(s, tag_o, hint);
  const fa::Step step = fa::fresh_area_step(st, tag_o, area, a, p_s, p_o, dv, fresh_travel_);
  if (step.new_episode) {
    row[COL_NPAIR] += 1.0;
    n_pair_part_ += 1.0;  // both spheres count it: halved in reduce_globals
  }
  const double fresh = step.grow + step.travel;
  if (fresh > 0.0) {
    const double g = tk::pair_gain_inv(law_.k_s, fresh, law_.gap_pair, inv_asp);
    const double dq =
      fa::fresh_area_charge(law_.k_s, step, dv) * tk::gain_cap_scale(g, law_.gain_cap);
    transfers_.push_back(std::make_pair(s, dq));
    tally_gain(g, ct::counts_pair(atom->tag[s], tag_o));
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
  const double rho = contact_rho(i);  // contact_radius (r when not given)
  const double f = radius_factor(rho, r);
  const double area = tk::hertz_area(r, overlap) * wall_fimp_[t] * (f * f);
  const double a = std::sqrt(r * overlap * wall_fqs_[t]) * f;
  double p[3] = {st[fa::POINT], st[fa::POINT + 1], st[fa::POINT + 2]};
  // wall_travel either: the wall point w = R_wall^T (x + r n), on the undeformed sphere (r,
  // not rho), in the wall's frame (update_wall_frames)
  double w[3] = {st[fa::POINT_PARTNER], st[fa::POINT_PARTNER + 1], st[fa::POINT_PARTNER + 2]};
  double n[3];
  // an undefined mean normal (opposite facets cancel): the point(s) of the last step stay
  if (ct::mean_normal(nsum, wsum, n)) {
    double n_frame[3];
    fa::quat_rotate(&wall_quat_[N_QUAT * m], n, n_frame);  // identity but for surface_ang_vel
    fa::body_point(quat(i), rho, n_frame, p);
    if (wall_either_) {
      const double *x = atom->x[i];
      const double c[3] = {x[0] + r * n[0], x[1] + r * n[1], x[2] + r * n[2]};
      fa::quat_rotate_inverse(&wall_frame_[N_QUAT * m], c, w);
      // an episode without a wall point (restarted from a run with wall_travel sphere, which
      // stores 0 0 0): it starts here, as if it had been there, instead of jumping from 0
      if (st[fa::PARTNER] == m + 1.0 && st[fa::POINT_PARTNER] == 0.0 &&
          st[fa::POINT_PARTNER + 1] == 0.0 && st[fa::POINT_PARTNER + 2] == 0.0)
        for (int d = 0; d < 3; d++) st[fa::POINT_PARTNER + d] = st[fa::ANCHOR_PARTNER + d] = w[d];
    }
  }
  const double a_i = asp(i);
  const double dv = tk::wall_transfer(row[COL_Q], a_i, 1.0, 1.0,
                                      phi_mesh_[m] - phi_type_[ti], law_.gap_wall,
                                      law_.image_factor);
  // partner id m + 1: a state never used (all zero) starts a new episode
  const fa::Step step =
    fa::fresh_area_step(st, m + 1.0, area, a, p, wall_either_ ? w : NULL, dv, fresh_travel_);
  if (step.new_episode) {
    row[COL_NWALL] += 1.0;
    n_wall_part_ += 1.0;
  }
  row[col_wall_area_ + m] = st[fa::S_MAX];
  if (overlap > row[col_wall_overlap_ + m]) row[col_wall_overlap_ + m] = overlap;
  const double fresh = step.grow + step.travel;
  if (fresh > 0.0) {
    const double g = tk::wall_gain(law_.k_s, fresh, law_.gap_wall, law_.image_factor, a_i);
    const double dq =
      fa::fresh_area_charge(law_.k_s, step, dv) * tk::gain_cap_scale(g, law_.gain_cap);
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
  // the rows' quaternion columns as of now (they are kept in quat_ during a run)
  if (fresh_)
    for (int i = 0; i < atom->nlocal; i++)
      std::memcpy(state_[i] + col_quat_, quat(i), sizeof(double) * N_QUAT);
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
  warn_corners();
}

/* ----------------------------------------------------------------------
   end of a run (RENEW or FRESH): one warning per mesh whose spheres touched facets
   more than 30 degrees apart, the count summed over ranks, then the counts restart.
   A sphere touching several facets of one mesh is one contact whose normal is the
   overlap-weighted mean of the facets': in a corner it swings as the overlaps change
   and the travel counts it (docs/model.md#corners-of-a-mesh). Results are unchanged.
------------------------------------------------------------------------- */

void FixTribocharge::warn_corners()
{
  if (corner_steps_.size() != static_cast<size_t>(nmesh_)) return;  // never counted
  std::vector<double> total(nmesh_, 0.0);
  if (nmesh_ > 0)
    MPI_Allreduce(corner_steps_.data(), total.data(), nmesh_, MPI_DOUBLE, MPI_SUM, world);
  for (int m = 0; m < nmesh_; m++) {
    if (total[m] > 0.0 && comm->me == 0) {
      char msg[768];
      std::snprintf(msg, sizeof(msg),
                    "fix tribocharge: mesh '%s': %.0f sphere-steps touched facets of this one "
                    "mesh more than 30 degrees apart (a corner within the mesh: one contact per "
                    "sphere and mesh, whose mean normal swings there and counts as travel); "
                    "split the mesh at its sharp edges into separate meshes "
                    "(docs/model.md#corners-of-a-mesh)",
                    mesh_ids_[m].c_str(), total[m]);
      error->warning(FLERR, msg);
    }
  }
  corner_steps_.assign(nmesh_, 0.0);
}

/* ---------------------------------------------------------------------- */

void FixTribocharge::grow_arrays(int nmax)
{
  // AtomVec::grow has already set atom->nmax, so the old size is tracked here
  const int old = nmax_;
  memory->grow(state_, nmax, ncol_, "fix_tribocharge:state");
  memory->grow(flags_, nmax, 2, "fix_tribocharge:flags");
  array_atom = state_;
  if (fresh_) quat_.resize(static_cast<size_t>(N_QUAT) * nmax, 0.0);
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
  if (fresh_) std::memcpy(quat(j), quat(i), sizeof(double) * N_QUAT);
  flags_[j][0] = flags_[i][0];
  flags_[j][1] = flags_[i][1];
}

/* ----------------------------------------------------------------------
   a new atom (insertion) starts uncharged, with no running collisions
------------------------------------------------------------------------- */

void FixTribocharge::set_arrays(int i)
{
  std::fill(state_[i], state_[i] + ncol_, 0.0);
  if (fresh_) std::fill(quat(i), quat(i) + N_QUAT, 0.0);
  flags_[i][0] = flags_[i][1] = 0;
}

/* ---------------------------------------------------------------------- */

int FixTribocharge::pack_exchange(int i, double *buf)
{
  std::memcpy(buf, state_[i], sizeof(double) * ncol_);
  if (fresh_) std::memcpy(buf + col_quat_, quat(i), sizeof(double) * N_QUAT);
  return ncol_;
}

/* ---------------------------------------------------------------------- */

int FixTribocharge::unpack_exchange(int nlocal, double *buf)
{
  std::memcpy(state_[nlocal], buf, sizeof(double) * ncol_);
  if (fresh_) std::memcpy(quat(nlocal), buf + col_quat_, sizeof(double) * N_QUAT);
  flags_[nlocal][0] = flags_from_row(nlocal);
  flags_[nlocal][1] = 0;
  return ncol_;
}

/* ---------------------------------------------------------------------- */

int FixTribocharge::pack_restart(int i, double *buf)
{
  buf[0] = ncol_ + 1;
  std::memcpy(buf + 1, state_[i], sizeof(double) * ncol_);
  if (fresh_) std::memcpy(buf + 1 + col_quat_, quat(i), sizeof(double) * N_QUAT);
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
  // renewal state in the file is dropped when the fix now runs without renewal; rows of
  // builds before the renewed flag had its own field (n_renew_v1) are converted
  const int n_renew = ncol_base_ + N_RENEW * (nmesh_ + MAXPARTNER);
  const int n_renew_v1 = ncol_base_ + N_RENEW_V1 * (nmesh_ + MAXPARTNER);
  const int n_fresh = ncol_base_ + N_QUAT + fa::STATE_SIZE * (nmesh_ + MAXPARTNER);
  // restart version 3 (episodes of 12 doubles): read only to drop them (law collision now)
  const int n_fresh_12 = ncol_base_ + N_QUAT + FRESH_STATE_SIZE_12 * (nmesh_ + MAXPARTNER);
  if (n == n_fresh_12 && fresh_)
    error_one(FLERR, "restart file holds fresh-area episodes of the 12-double layout (restart "
                     "version 3); this build stores 19 doubles per episode (version 4)");
  if (n != ncol_base_ && n != n_renew && n != n_fresh && n != n_renew_v1 && n != n_fresh_12) {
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
  const double *row = &extra[nlocal][m + 1];
  const int ncopy = n == ncol_ ? ncol_ : ncol_base_;
  std::memcpy(state_[nlocal], row, sizeof(double) * ncopy);
  std::fill(state_[nlocal] + ncopy, state_[nlocal] + ncol_, 0.0);
  if (renew_ && n == n_renew_v1) restore_renewal_v1(state_[nlocal], row);
  if ((n == n_fresh || n == n_fresh_12) != fresh_) {
    // the law changed at the restart: running collisions and episodes are dropped (the
    // collision law's partner slots and the fresh-area episodes share col_npartner_)
    std::fill(state_[nlocal] + col_wall_area_, state_[nlocal] + ncol_base_, 0.0);
  }
  if (fresh_) std::memcpy(quat(nlocal), state_[nlocal] + col_quat_, sizeof(double) * N_QUAT);
  flags_[nlocal][0] = flags_from_row(nlocal);
  flags_[nlocal][1] = 0;
}

/* ----------------------------------------------------------------------
   renewal state of a row written before the renewed flag had its own field
   (N_RENEW_V1 doubles per contact: L, then the previous normal, stored as 2n,
   exactly, once a contact had renewed under hybrid): L, n and the flag
------------------------------------------------------------------------- */

void FixTribocharge::restore_renewal_v1(double *row, const double *old)
{
  for (int c = 0; c < nmesh_ + MAXPARTNER; c++) {
    const double *o = old + ncol_base_ + N_RENEW_V1 * c;
    double *rs = row + col_wall_renew_ + N_RENEW * c;  // meshes, then the partner slots
    const bool renewed = o[1] * o[1] + o[2] * o[2] + o[3] * o[3] > 2.0;
    const double mark = renewed ? 2.0 : 1.0;
    rs[ct::ROLLED] = o[0];
    for (int d = 0; d < 3; d++) rs[ct::NORMAL + d] = o[1 + d] / mark;
    rs[ct::RENEWED] = renewed ? 1.0 : 0.0;
  }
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
  const bool angles = fresh_ && !rotation_args_.empty();  // else the layout of version 4
  list.push_back(angles ? RESTART_VERSION_FRESH_ANGLE
                 : fresh_ ? RESTART_VERSION_FRESH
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
  if (fresh_) {  // law fresh_area: each mesh's co-rotating frame (identical on every rank)
    for (int k = 0; k < N_QUAT * nmesh_; k++) list.push_back(wall_quat_[k]);
    if (angles)
      for (int m = 0; m < nmesh_; m++) list.push_back(wall_angle_[m]);
  }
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
  if (list[0] == RESTART_VERSION_FRESH_12 && fresh_)
    error->fix_error(FLERR, this,
                     "restart file holds fresh-area episodes of the 12-double layout (restart "
                     "version 3, before the footprint anchor); this build stores 19 doubles per "
                     "episode (version 4): restart from a file of this build, or start the "
                     "charging phase from a data file");
  const bool fresh_file =
    list[0] == RESTART_VERSION_FRESH || list[0] == RESTART_VERSION_FRESH_ANGLE;
  if (list[0] != RESTART_VERSION && list[0] != RESTART_VERSION_RENEW && !fresh_file &&
      list[0] != RESTART_VERSION_FRESH_12)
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
  if (list[0] == RESTART_VERSION_RENEW || fresh_file || list[0] == RESTART_VERSION_FRESH_12) {
    n_wall_renew_base_ = list[k++];
    n_pair_renew_base_ = list[k++];
  }
  wall_quat_.assign(N_QUAT * nmesh_, 0.0);
  if (fresh_file && fresh_)
    for (int q = 0; q < N_QUAT * nmesh_; q++) wall_quat_[q] = list[k++];
  wall_angle_.assign(nmesh_, 0.0);
  if (list[0] == RESTART_VERSION_FRESH_ANGLE && fresh_)
    for (int m = 0; m < nmesh_; m++) wall_angle_[m] = list[k++];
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
      const double *q = quat(list[k]);
      for (int c = 0; c < N_QUAT; c++) b[1 + c] = q[c];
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
      double *q = quat(first + k);
      for (int c = 0; c < N_QUAT; c++) q[c] = b[1 + c];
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
         quat_.capacity() * sizeof(double) +
         0.0;
}
