/* C entry point that replays an event trace with contact_state.h, storing the
   state as fix tribocharge does (per sphere: one slot per touching partner,
   one state per mesh; each owner of a pair keeps its own copy), for
   tests/plugin/test_contact_trace.py (ctypes; the trace:
   tests/data/contact_trace.json). */

#include <vector>

#include "contact_state.h"

namespace ct = tribodem::contact;

namespace {

const int MAXP = 16;                        // partner slots per sphere, as the fix
const int SLOT = 2 + ct::RENEW_SIZE;        // partner id, S_m [m^2], renewal state
const int WALL = 1 + ct::RENEW_SIZE;        // S_m [m^2], renewal state
const int REC = 8;                          // doubles per contact record

struct Replay {
  ct::Law law;
  ct::Renewal rn;
  bool renew, hybrid;
  int ns, nm;
  const double *sph;     // ns x 4: a_sp [m^2], phi [V], radius [m], q0 [C]
  const double *phi_w;   // nm [V]
  const double *pf;      // ns x ns x 2: pair (impact, quasi-static) factors
  const double *wf;      // ns x nm x 2: wall factors
  std::vector<double> q, slots, walls, counts;
  std::vector<int> np;
  std::vector<unsigned int> seen;
  std::vector<std::pair<int, double> > transfers;  // (sphere, dq) of this step, in order
  std::vector<std::pair<int, double> > wall_dq;    // (mesh, -dq) of this step
};

void tally(Replay &r, double g, bool count)
{
  if (g > r.counts[4]) r.counts[4] = g;
  if (count && g > 1.0) r.counts[5] += 1.0;
}

/* one owner s of a touching pair with o; n from the lower to the higher index */
bool pair_side(Replay &r, int s, int o, double area, const double *n, const double *omega)
{
  double *first = &r.slots[s * MAXP * SLOT];
  int k = ct::find_partner(first, r.np[s], SLOT, 0, o);
  if (k == r.np[s]) {
    if (r.np[s] == MAXP) return false;
    r.np[s]++;
    first[SLOT * k] = o;
    first[SLOT * k + 1] = 0.0;
    ct::renew_clear(first + SLOT * k + 2);
  }
  r.seen[s] |= 1u << k;
  double *slot = first + SLOT * k;
  const int lo = s < o ? s : o, hi = s < o ? o : s;
  const ct::Roller a = {r.sph[4 * lo + 2], omega + 3 * lo};
  const ct::Roller b = {r.sph[4 * hi + 2], omega + 3 * hi};
  const double f_qs = r.hybrid ? r.pf[2 * (s * r.ns + o) + 1] : 1.0;
  const ct::Touch t = ct::contact_touch(slot[1], r.renew ? slot + 2 : 0, area, f_qs, n, a, &b,
                                        r.rn);
  if (t.renewed) {
    const double *ps = r.sph + 4 * s, *po = r.sph + 4 * o;
    const ct::Transfer tr =
      ct::pair_collision(r.law, r.q[s], ps[0], ps[1], r.q[o], po[0], po[1], t.area);
    r.transfers.push_back(std::make_pair(s, tr.dq));
    r.counts[1] += 0.5;  // both owners count it
    r.counts[3] += 0.5;
    tally(r, tr.gain, ct::counts_pair(s, o));
  }
  return true;
}

/* partners of s not seen this step: separation, transfer, slot dropped (the last moves in) */
void end_pairs(Replay &r, int s)
{
  double *first = &r.slots[s * MAXP * SLOT];
  for (int k = r.np[s] - 1; k >= 0; k--) {
    if ((r.seen[s] >> k) & 1u) continue;
    double *slot = first + SLOT * k;
    const int o = static_cast<int>(slot[0]);
    const double *f = r.pf + 2 * (s * r.ns + o);
    const double area = ct::contact_separate(slot[1], r.renew ? slot + 2 : 0, r.hybrid, f[0], f[1]);
    const double *ps = r.sph + 4 * s, *po = r.sph + 4 * o;
    const ct::Transfer tr =
      ct::pair_collision(r.law, r.q[s], ps[0], ps[1], r.q[o], po[0], po[1], area);
    r.transfers.push_back(std::make_pair(s, tr.dq));
    r.counts[1] += 0.5;
    tally(r, tr.gain, ct::counts_pair(s, o));
    const int last = r.np[s] - 1;
    for (int c = 0; c < SLOT; c++) {
      slot[c] = first[SLOT * last + c];
      first[SLOT * last + c] = 0.0;
    }
    if ((r.seen[s] >> last) & 1u) r.seen[s] |= 1u << k;
    else r.seen[s] &= ~(1u << k);
    r.seen[s] &= ~(1u << last);
    r.np[s]--;
  }
}

void wall_transfer(Replay &r, int s, int m, double area)
{
  const double *ps = r.sph + 4 * s;
  const ct::Transfer tr = ct::wall_collision(r.law, r.q[s], ps[0], r.phi_w[m] - ps[1], area);
  r.transfers.push_back(std::make_pair(s, tr.dq));
  r.wall_dq.push_back(std::make_pair(m, -tr.dq));
  r.counts[0] += 1.0;
  tally(r, tr.gain, true);
}

}  // namespace

extern "C" {

/* Replay nstep steps.  law: k_s, gap_wall, gap_pair, image_factor, gain_cap, renewal factor
   F, dt, hybrid (0/1); spheres ns x 4 (a_sp, phi, radius, q0); phi_wall nm; pair_f ns x ns x 2
   and wall_f ns x nm x 2 (impact, quasi-static area factors, read under hybrid); ncontact
   per step, then the records (REC doubles each): kind (0 pair, 1 wall), sphere a, sphere b
   or mesh, area S [m^2], normal defined (1/0), normal (3; pair: from a to b); omega nstep x
   ns x 3 [rad/s].  Out: q after each step (nstep x ns) [C], the mesh charges after each
   step (nstep x nm) [C], counts (6): wall collisions, pair collisions (each pair once),
   wall renewals, pair renewals (each pair once), largest gain, transfers with g > 1.
   Returns 0, or -1 if a sphere touches more than 16 spheres at once. */
int tribo_contact_replay(const double *law, int ns, const double *spheres, int nm,
                         const double *phi_wall, const double *pair_f, const double *wall_f,
                         int nstep, const int *ncontact, const double *contacts,
                         const double *omega, double *q_out, double *wall_out, double *counts)
{
  Replay r;
  r.law.k_s = law[0];
  r.law.gap_wall = law[1];
  r.law.gap_pair = law[2];
  r.law.image_factor = law[3];
  r.law.gain_cap = law[4];
  r.rn.factor = law[5];
  r.rn.dt = law[6];
  r.renew = law[5] > 0.0;
  r.hybrid = law[7] != 0.0;
  r.ns = ns;
  r.nm = nm;
  r.sph = spheres;
  r.phi_w = phi_wall;
  r.pf = pair_f;
  r.wf = wall_f;
  r.q.assign(ns, 0.0);
  for (int s = 0; s < ns; s++) r.q[s] = spheres[4 * s + 3];
  r.slots.assign(ns * MAXP * SLOT, 0.0);
  r.walls.assign(ns * nm * WALL, 0.0);
  r.counts.assign(6, 0.0);
  r.np.assign(ns, 0);
  std::vector<double> wall_q(nm, 0.0);
  const double *rec = contacts;
  for (int step = 0; step < nstep; step++) {
    const double *om = omega + 3 * ns * step;
    r.transfers.clear();
    r.wall_dq.clear();
    r.seen.assign(ns, 0u);
    // walls touched this step: area and normal per (sphere, mesh)
    std::vector<double> w_area(ns * nm, 0.0), w_n(3 * ns * nm, 0.0);
    std::vector<int> w_has(ns * nm, 0);
    for (int c = 0; c < ncontact[step]; c++, rec += REC) {
      const int a = static_cast<int>(rec[1]), b = static_cast<int>(rec[2]);
      const bool defined = rec[4] != 0.0;
      if (rec[0] == 0.0) {
        // one orientation for both owners: from the lower to the higher index
        const double sign = a < b ? 1.0 : -1.0;
        const double n[3] = {sign * rec[5], sign * rec[6], sign * rec[7]};
        if (!pair_side(r, a, b, rec[3], defined ? n : 0, om)) return -1;
        if (!pair_side(r, b, a, rec[3], defined ? n : 0, om)) return -1;
      } else {
        w_area[a * nm + b] = rec[3];
        w_has[a * nm + b] = defined ? 1 : 0;
        for (int d = 0; d < 3; d++) w_n[3 * (a * nm + b) + d] = rec[5 + d];
      }
    }
    for (int s = 0; s < ns; s++) end_pairs(r, s);
    for (int s = 0; s < ns; s++)
      for (int m = 0; m < nm; m++) {
        double *w = &r.walls[WALL * (s * nm + m)];
        const double *f = r.wf + 2 * (s * nm + m);
        const double area = w_area[s * nm + m];
        if (area > 0.0) {
          const ct::Roller a = {spheres[4 * s + 2], om + 3 * s};
          const double *n = w_has[s * nm + m] ? &w_n[3 * (s * nm + m)] : 0;
          const ct::Touch t = ct::contact_touch(w[0], r.renew ? w + 1 : 0, area,
                                                r.hybrid ? f[1] : 1.0, n, a, 0, r.rn);
          if (t.renewed) {
            wall_transfer(r, s, m, t.area);
            r.counts[2] += 1.0;
          }
        } else if (w[0] > 0.0) {
          wall_transfer(r, s, m, ct::contact_separate(w[0], r.renew ? w + 1 : 0, r.hybrid, f[0],
                                                      f[1]));
        }
      }
    // every transfer used the charges of the start of the step; apply them now
    for (size_t k = 0; k < r.transfers.size(); k++) r.q[r.transfers[k].first] += r.transfers[k].second;
    for (size_t k = 0; k < r.wall_dq.size(); k++) wall_q[r.wall_dq[k].first] += r.wall_dq[k].second;
    for (int s = 0; s < ns; s++) q_out[step * ns + s] = r.q[s];
    for (int m = 0; m < nm; m++) wall_out[step * nm + m] = wall_q[m];
  }
  for (int k = 0; k < 6; k++) counts[k] = r.counts[k];
  return 0;
}
}
