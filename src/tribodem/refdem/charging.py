"""Per-primary-sphere condenser charging, with the semantics of ``fix tribocharge``.

SPEC §4: per collision (first touch to separation) of primary sphere i with a
surface j the largest Hertz contact area S_m = π R* δ (times the optional
stiffness correction) is tracked; at separation i gains Δq = k_s S_m ΔV and j
loses it. As in the LIGGGHTS fix (``liggghts_plugin/src/fix_tribocharge.cpp``):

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
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from tribodem.physics.charge import pair_gain, pair_transfer, transfer_gain, wall_transfer
from tribodem.refdem.scene import ChargeModel

__all__ = ["ChargeTracker"]

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]


def _cap_scale(gain: Array, cap: float) -> Array:
    """cap/g where a cap > 0 is set and g exceeds it, else 1 [-]."""
    if cap <= 0.0:
        return np.ones_like(gain)
    return np.where(gain > cap, cap / np.where(gain > 0.0, gain, 1.0), 1.0)


class ChargeTracker:
    """Charges, running collisions and counters of all primary spheres and walls."""

    def __init__(
        self,
        model: ChargeModel,
        a_sp: Array,
        phi: Array,
        wall_phi: Array,
        charge: Array | None = None,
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

    # ------------------------------------------------------------------
    def remap_pairs(self, new_keys: IntArray) -> None:
        """Carry running pair collisions over to a rebuilt candidate list (sorted keys)."""
        area = np.zeros(new_keys.shape[0])
        if self.pair_keys.size and new_keys.size:
            pos = np.searchsorted(self.pair_keys, new_keys)
            pos = np.minimum(pos, self.pair_keys.size - 1)
            hit = self.pair_keys[pos] == new_keys
            area[hit] = self.pair_area[pos[hit]]
        self.pair_area = area
        self.pair_keys = new_keys

    def begin_step(self) -> None:
        self._dq[:] = 0.0

    def pairs(
        self, ci: IntArray, cj: IntArray, touch: NDArray[np.bool_], idx: IntArray, area_now: Array
    ) -> None:
        """Update running pair collisions of candidate list (ci, cj).

        ``touch`` (ncand,) contact flags, ``idx`` the touching candidates and
        ``area_now`` their (corrected) contact areas this step [m²].
        """
        if idx.size:
            self.pair_area[idx] = np.maximum(self.pair_area[idx], area_now)
        ended = np.flatnonzero((self.pair_area > 0.0) & ~touch)
        if ended.size == 0:
            return
        m = self.model
        i, j, area = ci[ended], cj[ended], self.pair_area[ended]
        gain = pair_gain(m.k_s, area, m.gap_particle, self.a_sp[i], self.a_sp[j])
        dq = pair_transfer(
            self.q[i],
            self.a_sp[i],
            self.q[j],
            self.a_sp[j],
            area,
            m.k_s,
            dphi=self.phi[j] - self.phi[i],
            gap=m.gap_particle,
        )
        dq = dq * _cap_scale(gain, m.gain_cap)
        n = self._dq.shape[0]
        self._dq += np.bincount(i, dq, minlength=n) - np.bincount(j, dq, minlength=n)
        self.n_pair += np.bincount(i, minlength=n) + np.bincount(j, minlength=n)
        self.total_pair_collisions += int(ended.size)
        self._tally(gain)
        self.pair_area[ended] = 0.0

    def walls(self, mesh: int, spheres: IntArray, area_now: Array, overlap_now: Array) -> None:
        """Update wall collisions with ``mesh``: ``spheres`` touching it this step
        (unique) with their largest (corrected) contact areas [m²] and overlaps [m]."""
        running = self.wall_area[mesh]
        deepest = self.wall_overlap[mesh]
        touching = np.zeros(running.shape[0], dtype=bool)
        if spheres.size:
            touching[spheres] = True
            running[spheres] = np.maximum(running[spheres], area_now)
            deepest[spheres] = np.maximum(deepest[spheres], overlap_now)
        ended = np.flatnonzero((running > 0.0) & ~touching)
        if ended.size == 0:
            return
        m = self.model
        area = running[ended]
        gain = transfer_gain(m.k_s, area, m.gap_wall, m.image_factor, self.a_sp[ended])
        dq = wall_transfer(
            self.q[ended],
            self.a_sp[ended],
            area,
            m.k_s,
            self.wall_phi[mesh] - self.phi[ended],
            m.gap_wall,
            m.image_factor,
        )
        dq = dq * _cap_scale(gain, m.gain_cap)
        self._dq[ended] += dq
        self.wall_charge[mesh] -= float(dq.sum())
        self.n_wall[ended] += 1.0
        self.total_wall_collisions += int(ended.size)
        self._tally(gain)
        self.last_area[ended] = area
        self.last_overlap[ended] = deepest[ended]
        running[ended] = 0.0
        deepest[ended] = 0.0

    def end_step(self) -> None:
        self.q += self._dq

    def _tally(self, gain: Array) -> None:
        if gain.size:
            self.gain_max = max(self.gain_max, float(gain.max()))
            self.n_overshoot += int(np.count_nonzero(gain > 1.0))

    # ------------------------------------------------------------------
    def global_vector(self) -> list[float]:
        """``f_tribo[1..6]``: wall charge, particle charge [C], wall and pair
        collisions, largest gain, transfers with g > 1."""
        return [
            float(self.wall_charge.sum()),
            float(self.q.sum()),
            float(self.total_wall_collisions),
            float(self.total_pair_collisions),
            self.gain_max,
            float(self.n_overshoot),
        ]
