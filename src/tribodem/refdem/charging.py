"""Per-primary-sphere condenser charging, with the semantics of ``fix tribocharge``.

The per-contact rules below are those of the fix's state machine,
``liggghts_plugin/src/contact_state.h``; both replay the event trace
``tests/data/contact_trace.json`` to the same transfers (``tests/plugin/test_contact_trace.py``).

The condenser model (docs/fix_tribocharge.md): per collision (first touch to
separation) of primary sphere i with a surface j the largest Hertz contact area
S_m = π R* δ (times the optional stiffness correction) is tracked; at separation
i gains Δq = k_s S_m ΔV and j loses it. As in the LIGGGHTS fix
(``liggghts_plugin/src/fix_tribocharge.cpp``):

- one wall collision per (sphere, mesh): the overlap is the largest over the
  triangles the sphere touches, the collision ends in the first step with no
  touching triangle of that mesh;
- one pair collision per pair of primary spheres of different bodies;
- every transfer of a step uses the charges at the start of that step;
- gain guard: a transfer with gain g above ``gain_cap`` (> 0) is scaled by
  cap/g; the largest g and the number of transfers with g > 1 (a pair counted
  once) are reported;
- pair collisions count once per sphere (per-sphere counters) and once per
  pair (global counter).

Optional rolling renewal (``ChargeModel.rolling_renewal`` = F > 0; the rule
shared with ``fix tribocharge rolling_renewal F``, docs/refdem.md): an enduring
contact counts as one collision per F contact diameters of surface rolled through it.
Per step a contact persists, with the unit normal n (from sphere i towards
the contact: pair (x_j - x_i)/|x_j - x_i|, wall minus the outward wall normal)
and dn = n(now) - n(previous step),

    travel_i = R_i |dn - dt ω_i × n(now)|,   L += max(travel_i, travel_j) (pair)
                                                or travel_i (wall) [m];

when L >= F 2a (and L > 0), a = √(S/π) with S the current (corrected) contact area, the
charge moves exactly as at a separation with the S_m since the contact began
or the last renewal, counts as one collision, and S_m := S, L := 0. A step in which
the contact has no normal (a wall contact whose overlap-weighted facet normals cancel,
e.g. a sphere centred between opposite facets: :func:`mean_wall_normal`) makes no
rolling update: L and the stored normal are kept and no renewal is due (a contact
without a stored normal starts at L = 0 at its next step with one). F = 0:
none of this runs (bit-identical to the plain collision law, docs/model.md#collision-law).
For a wall that is a static mesh with a surface angular velocity Ω_wall (LIGGGHTS
``surface_ang_vel``), ω_i is ω_i - Ω_wall (docs/model.md#walls-with-a-surface-angular-velocity:
its facets do not turn, so they stand for the wall in its co-rotating frame); the engine
passes that difference as ``omega``.

``stiffness_correction = "hybrid"`` (docs/model.md#hybrid-correction; as ``fix tribocharge
stiffness_correction hybrid``): the engine hands over UNcorrected areas plus, per contact,
the impact factor (E*_sim/E*_real)^(2/5) and the quasi-static one ^(2/3) (``factors``).
A contact segment is first touch -> separation (a plain collision: impact factor) or one
that touched a renewal (first touch -> renewal, renewal -> renewal, renewal -> separation:
quasi-static factor; the running collision's ``renewed`` flag, set at a renewal and cleared
at separation); S_m is scaled at the transfer, and the renewal length 2a uses the
quasi-static-corrected current area. With F = 0 this is ``impact`` bit for bit.

``ChargeModel.law = "fresh_area"`` (docs/model.md#fresh-area-law): instead of the collision
bookkeeping above, every touching (sphere, partner) contact calls
:func:`tribodem.physics.fresh_area.fresh_area_step` each step with the inputs of
docs/model.md#inputs-per-step (the engine computes them: S impact-corrected, a from the
elastic Hertz force at the real modulus, p = R_i n̂ in the sphere's body frame), a contact
that did not touch is closed (:func:`~tribodem.physics.fresh_area.fresh_area_close`), and
Δq = :func:`~tribodem.physics.fresh_area.fresh_area_charge` moves with the charges at the
start of the step, each pair once (Δq_j = −Δq_i). Partner ids: the other sphere's index
(pairs), ``nspheres + mesh`` (walls). Episode memory: a pair's episode is dropped when the
pair leaves the candidate (neighbour) list (:meth:`ChargeTracker.remap_pairs`), a wall
episode is kept per (sphere, mesh) for the whole run. Counters: a new episode counts as a
collision (wall: per sphere; pair: per sphere and once per pair); the gain of a step is
that of its fresh area, g = k_s ΔS_fresh ξ z/(ε0 A_sp) (pair: k_s ΔS_fresh z (1/A_i +
1/A_j)/ε0), and ``gain_cap`` scales a step's Δq by cap/g where g > cap.
``ChargeModel.fresh_travel`` (``"path"`` or ``"footprint"``) is the kernel's travel rule
(docs/model.md#travel-at-the-footprints-resolution).
Budget (counters only, results unchanged): :class:`FreshAreaBudget` splits the fresh area
and charge of the walls and of the pairs into growth of a new episode, growth within a
continuing episode and travel, and counts new episodes, re-contacts and touching steps
(:meth:`ChargeTracker.fresh_area_budget`).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from tribodem.errors import EngineError
from tribodem.physics.charge import (
    gain_cap_scale,
    pair_gain,
    pair_transfer,
    renewal_length,
    surface_travel,
    wall_gain,
    wall_transfer,
)
from tribodem.physics.fresh_area import (
    A_LAST,
    GROWING,
    OPEN,
    PARTNER,
    POINT,
    POINT_PARTNER,
    S_MAX,
    FreshAreaStep,
    fresh_area_charge,
    fresh_area_close,
    fresh_area_state,
    fresh_area_step,
    travel_rule,
)
from tribodem.refdem.scene import ChargeModel

__all__ = ["BUDGET_PARTS", "NORMAL_CANCEL", "ChargeTracker", "FreshAreaBudget", "mean_wall_normal"]

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]


NORMAL_CANCEL = 1e-10
"""A wall contact's overlap-weighted normal sum |Σ δ_c n_c| at or below this fraction of
Σ δ_c defines no direction (opposite facets cancel, e.g. a sphere centred in a thin slot)
[-]; as ``NORMAL_CANCEL`` of ``fix tribocharge`` (contact_state.h)."""


def mean_wall_normal(nsum: Array, weight: Array) -> Array:
    """Unit contact normals nsum / |nsum| (k, 3) [-] from the overlap-weighted sums
    ``nsum`` = Σ δ_c n_c (k, 3) [m] and ``weight`` = Σ δ_c (k,) [m]; rows where the sum
    cancels (|nsum| <= :data:`NORMAL_CANCEL` · weight, or not finite) are zero, which
    the tracker reads as "no normal this step" (docs/refdem.md, rolling renewal)."""
    length = np.sqrt(np.einsum("ij,ij->i", nsum, nsum))
    ok = np.isfinite(length) & (length > NORMAL_CANCEL * weight)
    out = np.zeros_like(nsum)
    out[ok] = nsum[ok] / length[ok, None]
    return out


BUDGET_PARTS = ("grow_new", "grow_continuing", "travel")
"""Parts of a :class:`FreshAreaBudget`'s fresh area and charge: ΔS_grow of the first growth
run of a new episode (the loading that opens it), ΔS_grow of any later growth run of an
episode (S beyond S_max while touching, or at a re-contact within 2a), ΔS_travel."""
GAP_BINS = (1, 2, 11, 101, 1001)
"""Lower edges of the re-contact gap histograms: charging steps without touching [count]."""
DISTANCE_BINS = (1.0, 2.0, 5.0, 10.0)
"""Lower edges of the far re-contacts' distance histogram, ΔL / (2a) [-]."""


def _distance(p: Sequence[float], q: Sequence[float]) -> float:
    """|p − q| of two 3-vectors [m]."""
    return math.sqrt((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 + (p[2] - q[2]) ** 2)


def _bin(edges: tuple[float, ...], value: float) -> int:
    """Index of the histogram bin of ``value`` (the last edge <= value; 0 below all)."""
    return max(0, bisect.bisect_right(edges, value) - 1)


class FreshAreaBudget:
    """Where the fresh area and the charge of one kind of contact (walls or pairs) come from
    under the fresh-area law (docs/model.md#fresh-area-law). Counters only: the law never
    reads them.

    Per touching contact and step, :meth:`record` (given the episode state before the step)
    files the step's ΔS_grow [m²] as new-episode growth when it belongs to the first growth
    run of a new episode, else as continuing growth, and ΔS_travel [m²] as travel
    (:data:`BUDGET_PARTS`; the parts sum to Σ ΔS_fresh); :meth:`add_charge` does the same
    for the charge [C]. Counts: touching steps, new episodes (``first_contacts``: the key
    had no episode; ``far_recontacts``: a re-touch after a separation more than 2a from
    the last point), ``continued_recontacts`` (a re-touch within 2a), with histograms of
    the separation gap [steps] (:data:`GAP_BINS`) and of the far re-contacts' distance
    over 2a (:data:`DISTANCE_BINS`). ``travel_coarse`` [m²] is a jitter-free travel for
    comparison: Σ 2a d, counted each time the contact point is d ≥ 2a from an anchor
    (set at the episode's start), which then moves to it; steady rolling over L gives
    about 2aL, rocking within the footprint nothing.
    """

    def __init__(self) -> None:
        self.steps = 0
        """Charging steps so far (the tracker counts them) [count]."""
        self.touching_steps = 0
        self.first_contacts = 0
        self.far_recontacts = 0
        self.continued_recontacts = 0
        self.area = dict.fromkeys(BUDGET_PARTS, 0.0)
        """Fresh area by part [m²]."""
        self.charge = dict.fromkeys(BUDGET_PARTS, 0.0)
        """Charge by part [C] (walls: the spheres' gain; pairs: Σ |Δq_i|, each pair once)."""
        self.grow_new_far = 0.0
        """Part of ``area["grow_new"]`` from far re-contacts [m²]."""
        self.charge_new_far = 0.0
        """Part of ``charge["grow_new"]`` from far re-contacts [C]."""
        self.grow_at_recontact = 0.0
        """Part of ``area["grow_continuing"]`` in the steps of continued re-contacts [m²]."""
        self.travel_at_recontact = 0.0
        """Part of ``area["travel"]`` in the steps of continued re-contacts (the jump) [m²]."""
        self.travel_coarse = 0.0
        self.far_gap = [0] * len(GAP_BINS)
        self.continued_gap = [0] * len(GAP_BINS)
        self.far_distance = [0] * len(DISTANCE_BINS)
        # key -> [growth-run flag (0 none, 1 first run of a first contact, 2 first run of a
        # far re-contact), step of the last separation, anchor p (3), anchor q (3)]
        self._side: dict[int, list[float]] = {}

    def record(
        self,
        key: int,
        before: list[float],
        partner: int,
        st: FreshAreaStep,
        radius: float,
        point: list[float],
        point_partner: list[float] | None,
    ) -> int:
        """File one touching step of contact ``key``; ``before`` is its episode state before
        :func:`~tribodem.physics.fresh_area.fresh_area_step`, the other arguments that
        step's. Returns the step's growth flag: 0 continuing, 1 new episode (first
        contact), 2 new episode (far re-contact)."""
        self.touching_steps += 1
        q = [0.0, 0.0, 0.0] if point_partner is None else point_partner
        side = self._side.get(key)
        recontact = before[OPEN] != 1.0 and before[PARTNER] == float(partner)
        gap = self.steps - int(side[1]) if recontact and side is not None else 0
        if st.new_episode:
            if recontact:
                self.far_recontacts += 1
                self.far_gap[_bin(GAP_BINS, gap)] += 1
                moved = max(
                    _distance(point, before[POINT : POINT + 3]),
                    _distance(q, before[POINT_PARTNER : POINT_PARTNER + 3]),
                )
                two_a = 2.0 * max(before[A_LAST], radius)
                self.far_distance[_bin(DISTANCE_BINS, moved / two_a if two_a > 0.0 else 0.0)] += 1
            else:
                self.first_contacts += 1
            flag = (2 if recontact else 1) if st.grow > 0.0 else 0
            self._side[key] = [float(flag), 0.0, *point, *q]
        else:
            assert side is not None
            if recontact:
                self.continued_recontacts += 1
                self.continued_gap[_bin(GAP_BINS, gap)] += 1
                self.grow_at_recontact += st.grow
                self.travel_at_recontact += st.travel
            going = before[OPEN] == 1.0 and before[GROWING] == 1.0 and st.grow > 0.0
            flag = int(side[0]) if going else 0
            side[0] = float(flag)
            d = max(_distance(point, side[2:5]), _distance(q, side[5:8]))
            if d >= 2.0 * radius:
                self.travel_coarse += 2.0 * radius * d
                side[2:8] = [*point, *q]
        if flag:
            self.area["grow_new"] += st.grow
            if flag == 2:
                self.grow_new_far += st.grow
        else:
            self.area["grow_continuing"] += st.grow
        self.area["travel"] += st.travel
        return flag

    def closed(self, key: int) -> None:
        """Contact ``key`` separated in this step (its re-contact gap starts)."""
        side = self._side.get(key)
        if side is not None:
            side[1] = float(self.steps)

    def keep(self, keys: set[int]) -> None:
        """Forget the contacts whose keys are not in ``keys`` (as the tracker's episodes)."""
        self._side = {k: v for k, v in self._side.items() if k in keys}

    def add_charge(self, flags: Array, grow: Array, travel: Array) -> None:
        """Add the charge of one call's contacts [C]: ``grow`` and ``travel`` (k,) the
        growth and travel parts of each Δq (after the gain cap), ``flags`` (k,) the growth
        flags :meth:`record` returned."""
        new = flags > 0
        self.charge["grow_new"] += float(grow[new].sum())
        self.charge_new_far += float(grow[flags == 2].sum())
        self.charge["grow_continuing"] += float(grow[~new].sum())
        self.charge["travel"] += float(travel.sum())

    def as_dict(self) -> dict[str, object]:
        """The counters as plain JSON values (areas [m²], charges [C], counts)."""
        area = dict(self.area)
        area["total"] = sum(self.area.values())
        charge = dict(self.charge)
        charge["total"] = sum(self.charge.values())
        return {
            "steps": self.steps,
            "touching_steps": self.touching_steps,
            "new_episodes": self.first_contacts + self.far_recontacts,
            "first_contacts": self.first_contacts,
            "far_recontacts": self.far_recontacts,
            "continued_recontacts": self.continued_recontacts,
            "area": area,
            "charge": charge,
            "grow_new_far": self.grow_new_far,
            "charge_new_far": self.charge_new_far,
            "grow_at_recontact": self.grow_at_recontact,
            "travel_at_recontact": self.travel_at_recontact,
            "travel_coarse": self.travel_coarse,
            "gap_bins_steps": list(GAP_BINS),
            "far_gap": list(self.far_gap),
            "continued_gap": list(self.continued_gap),
            "distance_bins_2a": list(DISTANCE_BINS),
            "far_distance": list(self.far_distance),
        }


def _defined(normal: Array) -> NDArray[np.bool_]:
    """Rows of ``normal`` (k, 3) that give a direction: finite and not all zero."""
    return np.isfinite(normal).all(axis=1) & (normal != 0.0).any(axis=1)


class ChargeTracker:
    """Charges, running collisions and counters of all primary spheres and walls.

    Parameters
    ----------
    model : ChargeModel
        k_s, gaps, ξ, gain cap, rolling-renewal factor F.
    a_sp, phi : (n,) float
        Charged area per primary sphere [m²] and work function [V].
    wall_phi : (nmesh,) float
        Work function of each wall mesh [V].
    charge : (n,) float, optional
        Initial charges [C] (default zero).
    dt : float
        Timestep [s]; needed (> 0) only with rolling renewal.
    """

    def __init__(
        self,
        model: ChargeModel,
        a_sp: Array,
        phi: Array,
        wall_phi: Array,
        charge: Array | None = None,
        dt: float = 0.0,
    ) -> None:
        n = a_sp.shape[0]
        self.model = model
        self.a_sp = np.asarray(a_sp, dtype=float)
        self.phi = np.asarray(phi, dtype=float)
        self.wall_phi = np.asarray(wall_phi, dtype=float)
        nmesh = self.wall_phi.shape[0]
        self.q = np.zeros(n) if charge is None else np.array(charge, dtype=float)
        self.n_wall = np.zeros(n)
        self.n_pair = np.zeros(n)
        self.wall_area = np.zeros((nmesh, n))
        self.wall_overlap = np.zeros((nmesh, n))
        self.last_area = np.zeros(n)
        self.last_overlap = np.zeros(n)
        self.wall_charge = np.zeros(nmesh)
        self.pair_area = np.zeros(0)
        self.pair_keys = np.zeros(0, dtype=np.int64)
        self.total_wall_collisions = 0
        self.total_pair_collisions = 0
        self.gain_max = 0.0
        self.n_overshoot = 0
        self._dq = np.zeros(n)

        f = float(getattr(model, "rolling_renewal", 0.0))
        if not (f >= 0.0 and math.isfinite(f)):
            raise EngineError(
                f"reference charge model: rolling_renewal = {f!r}; give a finite factor >= 0 "
                "(0 switches the renewal off)"
            )
        if f > 0.0 and not dt > 0.0:
            raise EngineError(
                f"reference charge model: rolling_renewal {f!r} needs the timestep dt > 0 "
                f"(got {dt!r}); pass dt to ChargeTracker"
            )
        self.renewal = f
        """Rolling-renewal factor F [-] (0: off)."""
        self.dt = float(dt)
        # rolled length L [m] and previous normal of the running collisions
        self.wall_rolled = np.zeros((nmesh, n))
        self.wall_normal = np.zeros((nmesh, n, 3))
        self.pair_rolled = np.zeros(0)
        self.pair_normal = np.zeros((0, 3))
        self.wall_renewals = np.zeros(n)
        """Per-sphere wall renewals (included in ``n_wall``) [count]."""
        self.pair_renewals = np.zeros(n)
        """Per-sphere pair renewals (included in ``n_pair``) [count]."""
        self.total_wall_renewals = 0
        self.total_pair_renewals = 0
        self.hybrid = getattr(model, "stiffness_correction", "none") == "hybrid"
        """Hybrid area correction: transfers scaled by ``factors`` (module docstring)."""
        # the running collision has renewed (set at a renewal, cleared at separation; read
        # by the hybrid correction), as contact_state.h's RENEWED field
        self.wall_renewed = np.zeros((nmesh, n), dtype=bool)
        self.pair_renewed = np.zeros(0, dtype=bool)

        law = getattr(model, "law", "collision")
        if law not in ("collision", "fresh_area"):
            raise EngineError(
                f"reference charge model: law = {law!r}; give 'collision' or 'fresh_area'"
            )
        self.law: str = law
        """Charge law: ``collision`` or ``fresh_area`` (module docstring)."""
        travel = getattr(model, "fresh_travel", "path")
        try:
            self.fresh_rule = travel_rule(travel)
            """Travel rule of the fresh-area law (physics.fresh_area.TRAVEL_RULES)."""
        except EngineError:
            raise EngineError(
                f"reference charge model: fresh_travel = {travel!r}; give 'path' or "
                "'footprint' (docs/model.md#travel-at-the-footprints-resolution)"
            ) from None
        if law != "fresh_area" and travel != "path":
            raise EngineError(
                f"reference charge model: fresh_travel = {travel!r} with law {law!r}; the "
                "travel rule belongs to law 'fresh_area' (leave it 'path' or set the law)"
            )
        corr = getattr(model, "stiffness_correction", "none")
        if law == "fresh_area" and (f > 0.0 or corr not in ("impact", "none")):
            raise EngineError(
                "reference charge model: law 'fresh_area' with rolling_renewal "
                f"{f!r} and stiffness_correction {corr!r}; the law needs "
                "rolling_renewal 0 and stiffness_correction 'impact' (or 'none')"
            )
        self.wall_travel: str = getattr(model, "wall_travel", "sphere")
        """Travel of a wall contact (docs/model.md#travel-over-the-wall): ``sphere`` or
        ``either`` (the engine passes the wall point to :meth:`fresh_walls`)."""
        if self.wall_travel not in ("sphere", "either"):
            raise EngineError(
                f"reference charge model: wall_travel = {self.wall_travel!r}; give 'sphere' or "
                "'either' (docs/model.md#travel-over-the-wall)"
            )
        if law != "fresh_area" and self.wall_travel != "sphere":
            raise EngineError(
                f"reference charge model: wall_travel = {self.wall_travel!r} with law {law!r}; "
                "the wall travel belongs to law 'fresh_area' (leave it 'sphere' or set the law)"
            )
        rho = getattr(model, "contact_radius", None)
        if rho and law != "fresh_area":
            raise EngineError(
                "reference charge model: contact_radius belongs to law 'fresh_area' (the "
                f"collision law uses the sphere's radius); got law {law!r}"
            )
        # fresh-area episodes (physics.fresh_area state lists): per mesh {sphere: state},
        # per pair {candidate key: state}; the keys of the episodes open at the last step
        self.fresh_wall: list[dict[int, list[float]]] = [{} for _ in range(nmesh)]
        self.fresh_pair: dict[int, list[float]] = {}
        self._fresh_wall_open: list[set[int]] = [set() for _ in range(nmesh)]
        self._fresh_pair_open: set[int] = set()
        self.wall_budget = FreshAreaBudget()
        """Fresh-area budget of the wall contacts, keys mesh · n + sphere (counters only)."""
        self.pair_budget = FreshAreaBudget()
        """Fresh-area budget of the pair contacts, keys i · n + j (counters only)."""

    # ------------------------------------------------------------------
    def remap_pairs(self, new_keys: IntArray) -> None:
        """Carry running pair collisions over to a rebuilt candidate list (sorted keys)."""
        area = np.zeros(new_keys.shape[0])
        renew = self.renewal > 0.0
        if renew:
            rolled = np.zeros(new_keys.shape[0])
            normal = np.zeros((new_keys.shape[0], 3))
            renewed = np.zeros(new_keys.shape[0], dtype=bool)
        if self.pair_keys.size and new_keys.size:
            pos = np.searchsorted(self.pair_keys, new_keys)
            pos = np.minimum(pos, self.pair_keys.size - 1)
            hit = self.pair_keys[pos] == new_keys
            area[hit] = self.pair_area[pos[hit]]
            if renew:
                rolled[hit] = self.pair_rolled[pos[hit]]
                normal[hit] = self.pair_normal[pos[hit]]
                renewed[hit] = self.pair_renewed[pos[hit]]
        self.pair_area = area
        self.pair_keys = new_keys
        if self.law == "fresh_area":  # a pair that left the list forgets its episode
            keep = set(new_keys.tolist())
            self.fresh_pair = {k: v for k, v in self.fresh_pair.items() if k in keep}
            self._fresh_pair_open &= keep
            self.pair_budget.keep(keep)
        if renew:
            self.pair_rolled, self.pair_normal, self.pair_renewed = rolled, normal, renewed

    def begin_step(self) -> None:
        self._dq[:] = 0.0
        if self.law == "fresh_area":
            self.wall_budget.steps += 1
            self.pair_budget.steps += 1

    def pairs(
        self,
        ci: IntArray,
        cj: IntArray,
        touch: NDArray[np.bool_],
        idx: IntArray,
        area_now: Array,
        normal: Array | None = None,
        omega_i: Array | None = None,
        omega_j: Array | None = None,
        rad_i: Array | None = None,
        rad_j: Array | None = None,
        factors: tuple[Array, Array] | None = None,
    ) -> None:
        """Update running pair collisions of candidate list (ci, cj).

        ``touch`` (ncand,) contact flags, ``idx`` the touching candidates and
        ``area_now`` their (corrected) contact areas this step [m²]. With rolling
        renewal also, per touching candidate: ``normal`` (k, 3) unit vector from
        sphere i to sphere j [-], ``omega_i``, ``omega_j`` (k, 3) angular
        velocities [rad/s] and ``rad_i``, ``rad_j`` (k,) radii [m]. Hybrid
        correction: ``area_now`` uncorrected and ``factors`` = (impact, quasi-static)
        area factors of every candidate (ncand,) [-].
        """
        f_imp, f_qs = self._factors(factors, ci.shape[0])
        due = None
        if self.renewal > 0.0 and idx.size:
            if normal is None or omega_i is None or omega_j is None:
                raise EngineError(
                    "reference ChargeTracker.pairs: rolling_renewal > 0 needs the contact "
                    "normals, angular velocities and radii of the touching pairs"
                )
            assert rad_i is not None and rad_j is not None
            dn = normal - self.pair_normal[idx]
            due = self._roll(
                idx,
                self.pair_area,
                self.pair_rolled,
                self.pair_normal,
                area_now * f_qs[idx],
                normal,
                np.maximum(
                    surface_travel(rad_i, dn, self.dt, omega_i, normal),
                    surface_travel(rad_j, dn, self.dt, omega_j, normal),
                ),
            )
        if idx.size:
            self.pair_area[idx] = np.maximum(self.pair_area[idx], area_now)
        if due is not None and due[0].size:
            sel, now = due
            # a segment ending at a renewal touched one: quasi-static (hybrid; else factor 1)
            self._pair_transfer(ci[sel], cj[sel], self.pair_area[sel] * f_qs[sel])
            self.pair_renewed[sel] = True
            self.pair_renewals += np.bincount(ci[sel], minlength=self.q.size)
            self.pair_renewals += np.bincount(cj[sel], minlength=self.q.size)
            self.total_pair_renewals += int(sel.size)
            self.pair_area[sel] = area_now[now]
            self.pair_rolled[sel] = 0.0
        ended = np.flatnonzero((self.pair_area > 0.0) & ~touch)
        if ended.size == 0:
            return
        area = self.pair_area[ended]
        if self.hybrid:
            renewed = self.pair_renewed[ended] if self.renewal > 0.0 else False
            area = area * np.where(renewed, f_qs[ended], f_imp[ended])
        self._pair_transfer(ci[ended], cj[ended], area)
        self.pair_area[ended] = 0.0
        if self.renewal > 0.0:  # the next collision of the pair starts afresh
            self.pair_rolled[ended] = 0.0
            self.pair_normal[ended] = 0.0
            self.pair_renewed[ended] = False

    def _factors(self, factors: tuple[Array, Array] | None, size: int) -> tuple[Array, Array]:
        """(impact, quasi-static) area factors [-]: ``factors`` under the hybrid
        correction (required there), else ones (the areas come corrected)."""
        if not self.hybrid:
            one = np.ones(size)
            return one, one
        if factors is None:
            raise EngineError(
                "reference ChargeTracker: stiffness_correction 'hybrid' needs the impact and "
                "quasi-static area factors of every contact (factors=...)"
            )
        return factors

    def _pair_transfer(self, i: IntArray, j: IntArray, area: Array) -> None:
        """Move charge between spheres i and j for pair collisions with S_m ``area`` [m²]."""
        m = self.model
        gain = pair_gain(m.k_s, area, m.gap_particle, self.a_sp[i], self.a_sp[j])
        dq = pair_transfer(
            self.q[i],
            self.a_sp[i],
            self.phi[i],
            self.q[j],
            self.a_sp[j],
            self.phi[j],
            area,
            m.k_s,
            m.gap_particle,
        )
        dq = dq * gain_cap_scale(gain, m.gain_cap)
        n = self._dq.shape[0]
        self._dq += np.bincount(i, dq, minlength=n) - np.bincount(j, dq, minlength=n)
        self.n_pair += np.bincount(i, minlength=n) + np.bincount(j, minlength=n)
        self.total_pair_collisions += int(i.size)
        self._tally(gain)

    def _roll(
        self,
        sel: IntArray,
        running: Array,
        rolled: Array,
        prev_normal: Array,
        area_now: Array,
        normal: Array,
        travel: Array,
    ) -> tuple[IntArray, IntArray]:
        """Advance the rolled length of contacts ``sel`` (indices into ``running``), as
        ``contact::roll`` of contact_state.h.

        Contacts with no running collision (``running`` = 0: first step) or no stored
        normal yet start at L = 0; the others add ``travel`` [m]. Every contact stores
        ``normal`` as its previous normal. A contact whose ``normal`` gives no direction
        (a zero row: the wall normals cancelled; or not finite) is left alone this step:
        L and the stored normal are kept and it is not due (as ``fix tribocharge``).
        Returns the contacts due for a renewal (L >= F 2a, a = √(S/π), and L > 0) as
        indices into ``running`` and into ``sel``.
        """
        valid = _defined(normal)
        going = (running[sel] > 0.0) & (prev_normal[sel] != 0.0).any(axis=1)
        add = np.where(going, travel, 0.0)
        rolled[sel] = np.where(valid, np.where(going, rolled[sel] + add, 0.0), rolled[sel])
        prev_normal[sel] = np.where(valid[:, None], normal, prev_normal[sel])
        long = rolled[sel] >= renewal_length(self.renewal, area_now)
        due = valid & going & long & (rolled[sel] > 0.0)
        now = np.flatnonzero(due)
        return sel[now], now

    def walls(
        self,
        mesh: int,
        spheres: IntArray,
        area_now: Array,
        overlap_now: Array,
        normal: Array | None = None,
        omega: Array | None = None,
        radius: Array | None = None,
        factors: tuple[Array, Array] | None = None,
    ) -> None:
        """Update wall collisions with ``mesh``: ``spheres`` touching it this step
        (unique) with their largest (corrected) contact areas [m²] and overlaps [m].
        Hybrid correction: the areas uncorrected and ``factors`` = (impact,
        quasi-static) area factors (n,) of every sphere against this mesh [-].

        With rolling renewal also, per touching sphere: ``normal`` (k, 3) the unit
        vector from the sphere centre towards the mesh (the engine gives the
        overlap-weighted mean over the touched facets, as ``fix tribocharge``) [-],
        ``omega`` (k, 3) its angular velocity relative to the wall's surface rotation,
        ω - Ω_wall [rad/s], and ``radius`` (k,) [m].
        """
        running = self.wall_area[mesh]
        deepest = self.wall_overlap[mesh]
        f_imp, f_qs = self._factors(factors, running.shape[0])
        due = None
        if self.renewal > 0.0 and spheres.size:
            if normal is None or omega is None or radius is None:
                raise EngineError(
                    "reference ChargeTracker.walls: rolling_renewal > 0 needs the contact "
                    "normals, angular velocities and radii of the touching spheres"
                )
            prev = self.wall_normal[mesh]
            travel = surface_travel(radius, normal - prev[spheres], self.dt, omega, normal)
            due = self._roll(
                spheres,
                running,
                self.wall_rolled[mesh],
                prev,
                area_now * f_qs[spheres],  # hybrid: the enduring contact's a (else x 1)
                normal,
                travel,
            )
        touching = np.zeros(running.shape[0], dtype=bool)
        if spheres.size:
            touching[spheres] = True
            running[spheres] = np.maximum(running[spheres], area_now)
            deepest[spheres] = np.maximum(deepest[spheres], overlap_now)
        if due is not None and due[0].size:
            s, now = due
            s_m = running[s] * f_qs[s]  # hybrid: a segment ending at a renewal (else x 1)
            self._wall_transfer(mesh, s, s_m)
            self.last_area[s] = s_m
            self.wall_renewed[mesh][s] = True
            self.last_overlap[s] = deepest[s]
            self.wall_renewals[s] += 1.0
            self.total_wall_renewals += int(s.size)
            running[s] = area_now[now]
            deepest[s] = overlap_now[now]
            self.wall_rolled[mesh][s] = 0.0
        ended = np.flatnonzero((running > 0.0) & ~touching)
        if ended.size == 0:
            return
        area = running[ended]
        if self.hybrid:
            area = area * np.where(self.wall_renewed[mesh][ended], f_qs[ended], f_imp[ended])
        self._wall_transfer(mesh, ended, area)
        self.last_area[ended] = area
        self.last_overlap[ended] = deepest[ended]
        running[ended] = 0.0
        deepest[ended] = 0.0
        self.wall_renewed[mesh][ended] = False
        if self.renewal > 0.0:  # the next collision starts afresh
            self.wall_rolled[mesh][ended] = 0.0
            self.wall_normal[mesh][ended] = 0.0

    def _wall_transfer(self, mesh: int, s: IntArray, area: Array) -> None:
        """Move charge from ``mesh`` to spheres ``s`` (unique) with S_m ``area`` [m²]."""
        m = self.model
        gain = wall_gain(m.k_s, area, m.gap_wall, m.image_factor, self.a_sp[s])
        dq = wall_transfer(
            self.q[s],
            self.a_sp[s],
            area,
            m.k_s,
            self.wall_phi[mesh] - self.phi[s],
            m.gap_wall,
            m.image_factor,
        )
        dq = dq * gain_cap_scale(gain, m.gain_cap)
        self._dq[s] += dq
        self.wall_charge[mesh] -= float(dq.sum())
        self.n_wall[s] += 1.0
        self.total_wall_collisions += int(s.size)
        self._tally(gain)

    # ------------------------------------------------------------------ fresh-area law
    def fresh_pairs(
        self,
        keys: IntArray,
        i: IntArray,
        j: IntArray,
        area: Array,
        radius: Array,
        point_i: Array,
        point_j: Array,
    ) -> None:
        """Fresh-area step of the touching pairs (docs/model.md#fresh-area-law).

        ``keys`` (k,) their candidate keys i·n + j, ``i``, ``j`` (k,) sphere indices,
        ``area`` (k,) impact-corrected S [m²], ``radius`` (k,) a from the elastic force at
        the real modulus [m], ``point_i``, ``point_j`` (k, 3) each sphere's contact point
        R n̂ in its own body frame [m]. Open pairs that are not in ``keys`` are closed.
        """
        m = self.model
        dv = pair_transfer(
            self.q[i],
            self.a_sp[i],
            self.phi[i],
            self.q[j],
            self.a_sp[j],
            self.phi[j],
            1.0,
            1.0,
            m.gap_particle,
        )  # ΔV_i [V] at the start of the step (k_s = S = 1)
        dq = np.zeros(keys.size)
        fresh = np.zeros(keys.size)
        new = np.zeros(keys.size, dtype=bool)
        parts, flags = np.zeros((keys.size, 3)), np.zeros(keys.size)  # budget only
        states, touched, budget = self.fresh_pair, set(), self.pair_budget
        for c, key in enumerate(keys.tolist()):
            state = states.get(key)
            if state is None:
                state = states[key] = fresh_area_state()
            before = state[:]
            partner, pi, pj = int(j[c]), point_i[c].tolist(), point_j[c].tolist()
            st = fresh_area_step(
                state,
                partner,
                float(area[c]),
                float(radius[c]),
                pi,
                pj,
                float(dv[c]),
                self.fresh_rule,
            )
            dq[c] = fresh_area_charge(m.k_s, st, float(dv[c]))
            fresh[c] = st.fresh
            new[c] = st.new_episode
            touched.add(key)
            flags[c] = budget.record(key, before, partner, st, float(radius[c]), pi, pj)
            parts[c] = (st.grow, st.dv_run, st.travel)
        for key in self._fresh_pair_open - touched:
            fresh_area_close(states[key])
            budget.closed(key)
        self._fresh_pair_open = touched
        if keys.size == 0:
            return
        gain = pair_gain(m.k_s, fresh, m.gap_particle, self.a_sp[i], self.a_sp[j])
        scale = gain_cap_scale(gain, m.gain_cap)
        dq = dq * scale
        budget.add_charge(
            flags,
            np.abs(m.k_s * parts[:, 0] * parts[:, 1] * scale),
            np.abs(m.k_s * parts[:, 2] * dv * scale),
        )
        n = self._dq.shape[0]
        self._dq += np.bincount(i, dq, minlength=n) - np.bincount(j, dq, minlength=n)
        self.n_pair += np.bincount(i[new], minlength=n) + np.bincount(j[new], minlength=n)
        self.total_pair_collisions += int(np.count_nonzero(new))
        self._tally(gain)

    def fresh_walls(
        self,
        mesh: int,
        spheres: IntArray,
        area: Array,
        radius: Array,
        point: Array,
        wall_point: Array | None = None,
    ) -> None:
        """Fresh-area step of the spheres touching wall ``mesh`` (docs/model.md#fresh-area-law).

        ``spheres`` (k,) unique, ``area`` (k,) impact-corrected S, the largest over the
        touched facets [m²], ``radius`` (k,) a from the elastic force at the real modulus
        [m], ``point`` (k, 3) the contact point R n̂ in the sphere's body frame (for a
        static mesh with a surface angular velocity, in the drum's co-rotating frame) [m];
        ``wall_point`` (k, 3) the contact point in the wall's frame [m] under ``wall_travel
        either`` (the episode's partner point: ΔL = max(|Δp|, |Δw|),
        docs/model.md#travel-over-the-wall), None: none (0 0 0).
        Spheres whose episode with the mesh was open and that do not touch it are closed.
        """
        m = self.model
        partner = self.q.size + mesh  # the mesh's reserved id (sphere ids are 0 .. n-1)
        dv = wall_transfer(
            self.q[spheres],
            self.a_sp[spheres],
            1.0,
            1.0,
            self.wall_phi[mesh] - self.phi[spheres],
            m.gap_wall,
            m.image_factor,
        )  # ΔV_i [V] at the start of the step (k_s = S = 1)
        dq = np.zeros(spheres.size)
        fresh = np.zeros(spheres.size)
        new = np.zeros(spheres.size, dtype=bool)
        parts, flags = np.zeros((spheres.size, 3)), np.zeros(spheres.size)  # budget only
        states, touched, budget = self.fresh_wall[mesh], set(), self.wall_budget
        base = mesh * self.q.size  # budget key of (mesh, sphere)
        for c, s in enumerate(spheres.tolist()):
            state = states.get(s)
            if state is None:
                state = states[s] = fresh_area_state()
            before = state[:]
            p = point[c].tolist()
            w = None if wall_point is None else wall_point[c].tolist()
            st = fresh_area_step(
                state,
                partner,
                float(area[c]),
                float(radius[c]),
                p,
                w,
                float(dv[c]),
                self.fresh_rule,
            )
            dq[c] = fresh_area_charge(m.k_s, st, float(dv[c]))
            fresh[c] = st.fresh
            new[c] = st.new_episode
            touched.add(s)
            flags[c] = budget.record(base + s, before, partner, st, float(radius[c]), p, w)
            parts[c] = (st.grow, st.dv_run, st.travel)
        for s in self._fresh_wall_open[mesh] - touched:
            fresh_area_close(states[s])
            self.last_area[s] = states[s][S_MAX]
            budget.closed(base + s)
        self._fresh_wall_open[mesh] = touched
        if spheres.size == 0:
            return
        gain = wall_gain(m.k_s, fresh, m.gap_wall, m.image_factor, self.a_sp[spheres])
        scale = gain_cap_scale(gain, m.gain_cap)
        dq = dq * scale
        budget.add_charge(
            flags, m.k_s * parts[:, 0] * parts[:, 1] * scale, m.k_s * parts[:, 2] * dv * scale
        )
        self._dq[spheres] += dq
        self.wall_charge[mesh] -= float(dq.sum())
        self.n_wall[spheres[new]] += 1.0
        self.total_wall_collisions += int(np.count_nonzero(new))
        self._tally(gain)

    def end_step(self) -> None:
        self.q += self._dq

    def fresh_area_budget(self) -> dict[str, object]:
        """Where the fresh area and charge came from (:class:`FreshAreaBudget` of the walls
        and of the pairs, charging steps so far), as plain JSON values: areas [m²], charges
        [C], counts, and the timestep ``dt`` [s] the gaps in steps are measured with."""
        return {
            "law": self.law,
            "dt": self.dt,
            "parts": list(BUDGET_PARTS),
            "wall": self.wall_budget.as_dict(),
            "pair": self.pair_budget.as_dict(),
        }

    def _tally(self, gain: Array) -> None:
        if gain.size:
            self.gain_max = max(self.gain_max, float(gain.max()))
            self.n_overshoot += int(np.count_nonzero(gain > 1.0))

    # ------------------------------------------------------------------
    def global_vector(self) -> list[float]:
        """``f_tribo[1..8+M]`` in the order of ``fix tribocharge``
        (:mod:`tribodem.tribo_columns`): wall charge, particle charge [C], wall and pair
        collisions (renewals included), largest gain, transfers with g > 1, wall
        renewals, pair renewals (each pair once) [count], then the charge of each of the
        M meshes [C]."""
        return [
            float(self.wall_charge.sum()),
            float(self.q.sum()),
            float(self.total_wall_collisions),
            float(self.total_pair_collisions),
            self.gain_max,
            float(self.n_overshoot),
            float(self.total_wall_renewals),
            float(self.total_pair_renewals),
            *(float(c) for c in self.wall_charge),
        ]
