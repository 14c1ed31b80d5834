/* ----------------------------------------------------------------------
   tribodem: fix tribocharge for Debian's LIGGGHTS 3.8 (units si).

   Condenser model of contact electrification per primary sphere
   (docs/model.md; docs/fix_tribocharge.md).  Registered at run
   time by tribo_register.cpp (Debian's library cannot be rebuilt, so the
   FixStyle line below only documents the style name).
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
FixStyle(tribocharge,FixTribocharge)
#else

#ifndef LMP_FIX_TRIBOCHARGE_H
#define LMP_FIX_TRIBOCHARGE_H

#include <string>
#include <utility>
#include <vector>

#include "fix.h"

#include "contact_state.h"

namespace LAMMPS_NS {

class FixTribocharge : public Fix {
 public:
  FixTribocharge(class LAMMPS *, int, char **);
  ~FixTribocharge();
  int setmask();
  void init();
  void setup(int);
  void post_force(int);
  void post_run();

  double compute_vector(int);

  void grow_arrays(int);
  void copy_arrays(int, int, int);
  void set_arrays(int);
  int pack_exchange(int, double *);
  int unpack_exchange(int, double *);
  int pack_restart(int, double *);
  void unpack_restart(int, int);
  int size_restart(int);
  int maxsize_restart();
  void write_restart(FILE *);
  void restart(char *);

  int pack_comm(int, int *, double *, int, int *);
  void unpack_comm(int, int, double *);

  double memory_usage();

  // largest number of simultaneous sphere-sphere contacts per sphere
  static const int MAXPARTNER = 16;
  // largest number of wall meshes (one flag bit each)
  static const int MAXMESH = 16;

 private:
  enum StiffnessMode { STIFF_NONE = 0, STIFF_IMPACT, STIFF_QUASISTATIC, STIFF_HYBRID };

  // parameters (units si)
  tribodem::contact::Law law_;      // k_s [C m^-2 V^-1], gaps z [m], xi [1], gain cap [1]
  tribodem::contact::Renewal renewal_;  // rolling renewal factor F (0: off) [1], dt [s]
  bool renew_;          // renewal_.factor > 0: per-contact rolled length is tracked
  bool fresh_;          // law fresh_area (else the collision law)
  // law fresh_area: travel rule, fresh_area_kernel.h TRAVEL_PATH or TRAVEL_FOOTPRINT
  // (keyword fresh_travel path|footprint; docs/model.md, travel at the footprint's resolution)
  int fresh_travel_ = 0;
  bool fresh_travel_given_ = false;  // the keyword was given (refused with law collision)
  // contact_radius (law fresh_area only): per atom type the curvature radius rho [m] that
  // replaces a primary sphere's radius in the fresh-area inputs (0: the sphere's own);
  // empty: keyword not given (docs/model.md#contact-radius-of-the-fresh-area-law)
  std::vector<double> rho_type_;
  // contact_radius_factor(rho, r) of the last call and its arguments (a pure function; with
  // one sphere size the pow runs once): radius_factor
  double rf_rho_ = -1.0, rf_r_ = -1.0, rf_f_ = 1.0;
  double radius_factor(double rho, double r);
  // wall_travel either (law fresh_area only): the partner point of a wall episode is the
  // contact point in the wall's frame, w = R_wall(t)^T (x + r n) [m], so the travel is the
  // larger of the travels over the sphere and over the wall (docs/model.md#travel-over-the-wall);
  // wall_travel sphere (default): no partner point (0 0 0), bit-identical to before
  bool wall_either_ = false;
  bool wall_travel_given_ = false;
  int stiffness_mode_;
  int ntypes_;
  std::vector<double> phi_type_;   // work function per atom type [V], index 1..ntypes
  std::vector<double> a_sp_;       // charged area per primary sphere per type [m^2]
  // a_sp_radius: per type, (radius [m], A_sp [m^2]) sorted by radius; empty: a_sp_[type]
  std::vector<std::vector<std::pair<double, double> > > asp_table_;
  std::vector<double> e_real_;     // real Young's modulus per type [Pa]
  int nmesh_;
  std::vector<std::string> mesh_ids_;
  std::vector<double> phi_mesh_;   // work function per wall mesh [V]
  // mesh_spin ID W ax ay az: the surface angular velocity of a static mesh with
  // surface_ang_vel, W [rad/s] (a number, or the equal-style variable v_NAME) about the
  // axis a (not normalised), per mesh in the order of `meshes`; given: false for none
  struct Spin {
    bool given;
    double omega;          // W [rad/s] when a number
    std::string variable;  // NAME of v_NAME, else empty
    int ivar;              // its index, found in init()
    double axis[3];
  };
  std::vector<Spin> spin_;
  std::vector<std::pair<std::string, Spin> > spin_args_;  // as parsed, resolved in check_args
  // mesh_rotation ID W ax ay az (wall_travel either): a mesh turned rigidly by `fix move/mesh
  // ... rotate origin 0 0 0 axis a period 2 pi/W`, W [rad/s] a number; per mesh in the order
  // of `meshes` (given: false for none); its frame at time t is the rotation by W t about a
  std::vector<Spin> rotation_;
  std::vector<std::pair<std::string, Spin> > rotation_args_;
  // law fresh_area: per mesh the angle its mesh_rotation has turned it by, the sum of W dt
  // over the steps [rad] (restarted: LIGGGHTS 3.8's simulation time restarts at 0)
  std::vector<double> wall_angle_;
  // wall_travel either: per mesh the wall's frame this step (4, a quaternion, wall to space):
  // mesh_rotation: the rotation by wall_angle_; mesh_spin: wall_quat_; else the identity
  std::vector<double> wall_frame_;
  std::string init_charge_name_;   // atom-style variable of initial charges [C], or empty
  bool init_charge_pending_;       // apply it at the next setup (not after a restart)

  // derived in init()
  std::vector<class FixMeshSurface *> meshes_;
  class FixMultisphere *fix_ms_;
  std::vector<double> pair_factor_;   // area correction, (ntypes+1)^2, symmetric
  double uniform_pair_factor_;        // the factor when it is the same for all pairs, else -1
  std::vector<double> wall_factor_;   // area correction, nmesh x (ntypes+1)
  // hybrid only (docs/model.md#hybrid-correction): S_m is stored uncorrected (the factors
  // above are 1) and scaled at the transfer: impact factor for a plain collision,
  // quasi-static factor for a segment that touched a renewal; same layouts as above
  bool hybrid_;
  std::vector<double> pair_fimp_, pair_fqs_, wall_fimp_, wall_fqs_;
  bool warned_no_history_;

  // per-atom state: one row of ncol_ doubles per atom (see .cpp for layout)
  int ncol_;
  int nmax_;    // rows allocated in state_ and flags_
  int col_wall_area_, col_wall_overlap_, col_npartner_, col_partner_;
  // rolling renewal only (renew_): per mesh m and per partner slot k, the renewal state of
  // contact_state.h (RENEW_SIZE doubles: rolled length L, previous normal, renewed flag)
  int ncol_base_;   // row length without the renewal columns (the layout of F = 0)
  int col_wall_renew_, col_pair_renew_;
  // law fresh_area only (fresh_): orientation quaternion (4) [1], then one episode state
  // (fresh_area_kernel.h, STATE_SIZE = 19 doubles) per mesh m and per pair slot k
  int col_quat_, col_fresh_wall_, col_fresh_pair_;
  // law fresh_area: per atom (owned and ghost) its orientation quaternion (4) [1], next to each
  // other (the rows are long); it holds the value during a run, the rows' col_quat_ columns
  // are filled from it when a row leaves (pack_exchange, pack_restart, post_run) and read
  // into it when one arrives (unpack_exchange, unpack_restart)
  std::vector<double> quat_;
  double *quat(int i);  // the 4 doubles of atom i in quat_
  std::vector<double> wall_quat_;  // per mesh: the co-rotating frame's quaternion (4) [1]
  double **state_;
  // compact per-atom state next to each other: [0] mirror of the row, bits 0-7 running pair
  // collisions, bit 8+m running wall collision with mesh m (rebuilt from rows on arrival);
  // [1] bit k: partner slot k in contact this step
  int **flags_;
  std::vector<std::pair<int, double> > transfers_;  // (local atom, dq [C]) of this step
  // scratch of the pair loops, kept between steps: the touching candidate pairs of this step
  // (touching_pairs), their atoms, candidate index and squared centre distance [m^2]
  std::vector<int> touch_i_, touch_j_, touch_c_;
  std::vector<double> touch_rsq_;
  // candidate pairs of the pair loops (update_candidates), not migrated: per list entry ii
  // the range cand_first_[ii] .. cand_first_[ii + 1] of cand_j_; the positions when chosen
  // (3 per atom, owned and ghost) and what they were chosen for
  std::vector<int> cand_first_, cand_j_;
  std::vector<int> cand_slot_;     // per candidate: its pair slot at i and at j last (-1: none)
  std::vector<double> cand_x_;
  double cand_margin_ = 0.0;          // [m]
  bigint cand_ncalls_ = -1;           // neighbor->ncalls when chosen (-1: choose again)
  const void *cand_list_ = NULL, *cand_xptr_ = NULL;
  int cand_inum_ = -1, cand_nall_ = -1;
  int cand_epoch_ = 0;                // +1 each time they are chosen
  bigint cand_step_ = -1;             // the step update_candidates last ran
  // law fresh_area, per local atom and pair slot: the epoch in which the slot's closed
  // episode was found surely kept (end_pair_contacts), 0: not; valid this step: kept_valid_
  std::vector<int> kept_epoch_;
  bool kept_valid_ = false;
  // integrate_orientations, not migrated: per body tag the pass that met it first and the
  // row of quat_pre_ (q, omega before the step, that sphere's index) it met it with
  std::vector<int> quat_seen_, quat_lead_;
  std::vector<double> quat_pre_;
  int quat_pass_ = 0;
  double n_lost_part_;              // collisions dropped because the partner vanished
  std::vector<double> wall_overlap_;  // current largest overlap per local atom, no-history path
  // no-history path, renewal: per local atom the overlap-weighted normal sum (3) and the sum
  // of the overlaps [m] (1)
  std::vector<double> wall_normal_;
  // a corner within a mesh (docs/model.md#corners-of-a-mesh), a diagnostic only (RENEW or
  // FRESH: the normals are summed anyway): per mesh the sphere-steps this run in which a
  // touched facet's unit vector is more than 30 degrees from the first touched facet's;
  // no-history path: per local atom that first unit vector (3) and whether it saw a corner
  std::vector<double> corner_steps_;
  std::vector<double> wall_first_;
  std::vector<char> wall_corner_;
  // rolling renewal: Omega_wall of each mesh (3 per mesh) [rad/s], the surface angular velocity
  // of a static mesh with `surface_ang_vel` (else 0), refreshed every step (it may be a variable)
  std::vector<double> wall_spin_;
  std::vector<int> tri_index_;        // triangle id -> local index (owned or ghost)
  // what tri_index_ was built for (index_wall_triangles): mesh index (-1: none), neighbor
  // ->ncalls, triangle count, the TriMesh
  int tri_index_mesh_ = -1;
  bigint tri_index_ncalls_ = -1;
  int tri_index_ntri_ = -1;
  const void *tri_index_ptr_ = NULL;

  // global accumulators: values restored from a restart plus this run's partial sums
  std::vector<double> wall_charge_base_, wall_charge_part_;  // [C]
  double n_wall_base_, n_wall_part_;
  double n_pair_base_, n_pair_part_;     // part counts each collision twice (both spheres)
  double gmax_base_, gmax_part_;
  double n_over_base_, n_over_part_;
  double n_wall_renew_base_, n_wall_renew_part_;   // renewals, counted like collisions
  double n_pair_renew_base_, n_pair_renew_part_;   // part counts each renewal twice
  bool reduced_valid_;
  std::vector<double> reduced_;
  bigint n_over_warned_;

  // keywords given (parse_args)
  struct Given {
    bool phi, asp, e_real, meshes, phi_mesh;
  };
  bool phi_keyword_, e_real_keyword_;  // work_function / youngs_real given as keywords
  void parse_args(int narg, char **arg);
  int parse_number_keyword(char **arg, int iarg, int narg);
  int parse_type_keyword(char **arg, int iarg, int narg, Given &given);
  int parse_mesh_keyword(char **arg, int iarg, int narg, Given &given);
  int parse_mode_keyword(char **arg, int iarg, int narg);
  int parse_asp_radius_keyword(char **arg, int iarg, int narg);
  int parse_contact_radius_keyword(char **arg, int iarg, int narg);
  int parse_spin_keyword(char **arg, int iarg, int narg);
  void resolve_spins();
  void resolve_mesh_list(const std::vector<std::pair<std::string, Spin> > &args,
                         std::vector<Spin> &out, const char *keyword);
  void check_rotations();
  void update_wall_frames();
  int parse_count(char **arg, int iarg, int narg, const char *what, int lo, int hi);
  void check_args(const Given &given);
  double parse_double(char **arg, int iarg, int narg, const char *keyword, const char *unit,
                      bool positive);

  void check_context();
  void find_multisphere();
  void bind_meshes();
  void read_type_properties();
  bool read_type_property(const char *name, const char *unit, bool positive,
                          std::vector<double> &values);
  void check_spins();
  void report_surface_spin();
  void check_wall_fixes();
  void build_area_factors();
  double estar_sim(int ti, int tj);
  double asp(int i);                 // A_sp of atom i (local or ghost) [m^2]
  double asp_lookup(int i, int t);   // ... from the a_sp_radius table of type t
  void check_asp_tables();

  template <bool RENEW> void pair_contacts();
  template <bool RENEW> void collision_pair_side(int s, int o, double area, const double *n,
                                                 int lo, int hi, int &hint);
  template <bool FRESH> int pair_slot(int s, double tag_o, int &hint);
  void update_candidates(class NeighList *list, bool all);
  int touching_pairs(class NeighList *list);
  void prefetch_pair(int p);
  void drop_pair_slot(int i, int k, int &np, unsigned int &seen);
  void end_pair_contacts();
  template <bool RENEW, bool FRESH> void wall_contacts(int imesh);
  template <bool NORMALS> void scan_wall_triangles(int m);
  void index_wall_triangles(int m);
  template <bool NORMALS> void wall_touch_from_history(int i, int m, double &overlap,
                                                       double *nsum, double &wsum,
                                                       bool &corner);
  void warn_corners();
  template <bool RENEW> void collision_wall(int i, int m, double overlap, const double *nsum,
                                            double wsum);
  void wall_transfer_now(int i, int m, double area);
  void integrate_orientations();
  void pair_contacts_fresh();
  void pair_points(int i, int j, double dist, double *p_i, double *p_j);
  void fresh_pair_side(int s, int o, double area, double a, const double *p_s,
                       const double *p_o, double inv_asp, double dv, int &hint);
  void fresh_wall(int i, int m, double overlap, const double *nsum, double wsum);
  double contact_rho(int i) const;   // rho of atom i (local or ghost) [m]
  void update_wall_spin();
  int flags_from_row(int i) const;
  void restore_renewal_v1(double *row, const double *old);
  void tally_gain(double g, bool count_overshoot);
  void error_one(const char *file, int line, const char *msg);
  void reduce_globals();
};

}  // namespace LAMMPS_NS

#endif
#endif
