"""The fresh-area charge law as an engine-independent state machine (docs/model.md#fresh-area-law).

A contact moves charge in proportion to the contact area that is new to it,

    Δq = k_s (ΔS_grow ΔV_run + ΔS_travel ΔV)   [C]    (docs/model.md#charge-of-a-step)

with, per step and per contact episode (docs/model.md#fresh-area-of-a-step),

    ΔS_grow   = max(0, S − S_max)                       [m²]
    ΔS_travel = (a_prev + a) ΔL,  ΔL = |p − p_prev|     [m²]   (rule "path")
    ΔS_travel = (a_A + a) d  if d ≥ 2 max(a_A, a), else 0 [m²]   (rule "footprint")

(the footprint rule, docs/model.md#travel-at-the-footprints-resolution: d = |p − p_A| the
distance from the episode's anchor point p_A, pairs the larger of both spheres'; the anchor
moves to p when travel counts, so a point jittering within 2a of it adds nothing)

S = π a² the real-modulus contact area (impact correction while loading), a the real-modulus
contact radius from the contact force, p the contact point on the sphere's surface in its
body frame, S_max the largest area of the episode, ΔV the potential difference at the start
of the step and ΔV_run the one frozen at the first step of the current growth run
(docs/model.md#potential-difference-of-a-growth-run), which makes one binary impact give
exactly Eq. 4 of Pei, Wu & Adams (2015) with the real S_m.

An episode (docs/model.md#contact-episodes) belongs to one (sphere, partner) key. A contact
that touches on consecutive steps continues it; a re-contact after a separation continues it
when the partner is the same and the contact point lies within 2a of the previous one (in the
sphere's body frame; pairs: both spheres' points), otherwise a new episode starts
(S_max := 0, no travel). So chatter of a resting contact adds no fresh area. For a wall
with a surface angular velocity the engine gives p in the drum's co-rotating frame
(docs/model.md#inputs-per-step). Pure Python (math only): one contact at a time.

The functions mirror the C++ kernel that the plugin will use (``tribocharge_kernel.h``
style: stateless, the state a flat array of :data:`STATE_SIZE` doubles passed in and
updated in place, arguments in the same order). The reference DEM calls it for every
touching contact; ``fix tribocharge`` runs the C++ mirror (docs/model.md#status-by-engine).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, MutableSequence, Sequence
from typing import NamedTuple

from tribodem.errors import EngineError

__all__ = [
    "STATE_FIELDS",
    "STATE_SIZE",
    "TRAVEL_FOOTPRINT",
    "TRAVEL_PATH",
    "TRAVEL_RULES",
    "FreshAreaStep",
    "FreshAreaTracker",
    "fresh_area_charge",
    "fresh_area_close",
    "fresh_area_state",
    "fresh_area_step",
    "travel_rule",
]

# Layout of one episode's state (docs/model.md#restart-state); one double each, so a
# restart file or a per-atom array stores it unchanged. Partner ids are integers < 2^53.
OPEN = 0  # 1: touching at the last step, 0: separated (or never touched)
GROWING = 1  # 1: the area grew at the last touching step (a growth run is running)
PARTNER = 2  # partner id >= 0 (sphere tag, or a wall id the engine reserves); -1: none
S_MAX = 3  # largest area of the episode [m²]
A_LAST = 4  # contact radius a at the last touching step [m]
DV_RUN = 5  # ΔV frozen at the first step of the current growth run [V]
POINT = 6  # 6..8: last contact point of the sphere, body frame [m]
POINT_PARTNER = 9  # 9..11: last contact point of the partner sphere, its body frame [m]
ANCHOR = 12  # 12..14: anchor point of the sphere (footprint rule), body frame [m]
ANCHOR_PARTNER = 15  # 15..17: the partner sphere's anchor point, its body frame [m]
A_ANCHOR = 18  # contact radius a at the anchor [m]
STATE_SIZE = 19
"""Number of doubles in one episode's state."""
STATE_FIELDS = (
    "open",
    "growing",
    "partner",
    "s_max",
    "a_last",
    "dv_run",
    "px",
    "py",
    "pz",
    "qx",
    "qy",
    "qz",
    "ax",
    "ay",
    "az",
    "bx",
    "by",
    "bz",
    "a_anchor",
)
"""Names of the :data:`STATE_SIZE` entries, in order."""

# The travel rule (docs/model.md#travel-at-the-footprints-resolution), the last argument of
# fresh_area_step in both languages (fresh_area_kernel.h: fresh::TRAVEL_PATH, ...).
TRAVEL_PATH = 0
"""Travel rule "path": ΔS_travel = (a_prev + a) |p − p_prev| every touching step."""
TRAVEL_FOOTPRINT = 1
"""Travel rule "footprint": ΔS_travel = (a_A + a) d each time the point is d ≥ 2 max(a_A, a)
from the episode's anchor, which then moves to it."""
TRAVEL_RULES = {"path": TRAVEL_PATH, "footprint": TRAVEL_FOOTPRINT}
"""Names of the travel rules (case key ``[charge] fresh_travel``, fix keyword
``fresh_travel``) -> the kernel's rule argument."""

_ORIGIN = (0.0, 0.0, 0.0)


class FreshAreaStep(NamedTuple):
    """Fresh area of one contact in one step.

    Attributes
    ----------
    grow : float
        ΔS_grow, growth of the area beyond the episode's largest [m²].
    travel : float
        ΔS_travel, area swept by the moving contact point [m²]: (a_prev + a) ΔL (path
        rule) or (a_A + a) d at an anchor jump (footprint rule).
    dv_run : float
        ΔV the growth part moves charge with (frozen at the growth run's first step) [V].
    new_episode : bool
        Whether this step started a new episode.
    """

    grow: float
    travel: float
    dv_run: float
    new_episode: bool

    @property
    def fresh(self) -> float:
        """ΔS_fresh = ΔS_grow + ΔS_travel [m²]."""
        return self.grow + self.travel


def fresh_area_state() -> list[float]:
    """State of a key that has no episode yet: closed, no partner, zero areas [-]."""
    state = [0.0] * STATE_SIZE
    state[PARTNER] = -1.0
    return state


def _distance(p: Sequence[float], q: Sequence[float]) -> float:
    """|p − q| of two 3-vectors [m]."""
    return math.sqrt((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 + (p[2] - q[2]) ** 2)


def _check(state: Sequence[float], partner: int, area: float, radius: float, dv: float) -> None:
    if partner < 0:
        raise EngineError(
            f"fresh-area step: partner id {partner!r}; give an id >= 0 (-1 marks an empty state)"
        )
    if len(state) != STATE_SIZE:
        raise EngineError(
            f"fresh-area state has {len(state)} entries, expected {STATE_SIZE} "
            "(tribodem.physics.fresh_area.STATE_FIELDS); rebuild it with fresh_area_state()"
        )
    if not (area >= 0.0 and radius >= 0.0 and math.isfinite(area + radius + dv)):
        raise EngineError(
            f"fresh-area step: area {area!r} m², radius {radius!r} m, dv {dv!r} V; "
            "give finite values with area, radius >= 0"
        )


def fresh_area_step(
    state: MutableSequence[float],
    partner: int,
    area: float,
    radius: float,
    point: Sequence[float],
    point_partner: Sequence[float] | None,
    dv: float,
    rule: int = TRAVEL_PATH,
) -> FreshAreaStep:
    """Advance one touching contact by one step; returns its fresh area (state updated).

    Parameters
    ----------
    state : (STATE_SIZE,) float, updated in place
        The episode state of this (sphere, partner) key (:func:`fresh_area_state` if new).
    partner : int
        Partner id >= 0: the other sphere's tag, or an id the engine reserves for a wall
        mesh (-1 marks an empty state).
    area : float
        Real-modulus contact area S = π a² this step, impact-corrected [m²].
    radius : float
        Real-modulus contact radius a from the contact force this step [m].
    point : (3,) float
        Contact point of the sphere: R n̂ in its body frame, n̂ towards the contact [m].
    point_partner : (3,) float or None
        The same for the partner sphere in its own body frame; None for a wall [m].
    dv : float
        ΔV of this contact at the start of the step, as seen from the sphere [V].
    rule : int
        Travel rule, :data:`TRAVEL_PATH` (default) or :data:`TRAVEL_FOOTPRINT`
        (docs/model.md#travel-at-the-footprints-resolution). Both keep the anchor in the
        state; only the footprint rule counts travel from it.

    Returns
    -------
    FreshAreaStep
        ΔS_grow, ΔS_travel [m²] and the ΔV of the growth part [V]
        (docs/model.md#fresh-area-of-a-step).

    Raises
    ------
    EngineError
        Wrong state length, a negative partner id, negative or non-finite inputs, an
        unknown rule.
    """
    _check(state, partner, area, radius, dv)
    if rule not in (TRAVEL_PATH, TRAVEL_FOOTPRINT):
        raise EngineError(
            f"fresh-area step: travel rule {rule!r}; give TRAVEL_PATH (0) or TRAVEL_FOOTPRINT (1)"
        )
    q = _ORIGIN if point_partner is None else point_partner
    same = state[PARTNER] == float(partner)
    moved = 0.0
    if same:
        old_p = (state[POINT], state[POINT + 1], state[POINT + 2])
        old_q = (state[POINT_PARTNER], state[POINT_PARTNER + 1], state[POINT_PARTNER + 2])
        # pair: the larger of both spheres' travel, symmetric in i and j (both ranks agree)
        moved = max(_distance(point, old_p), _distance(q, old_q))
    # docs/model.md#contact-episodes: continue while touching, or re-contact within 2a
    cont = same and (state[OPEN] == 1.0 or moved <= 2.0 * max(state[A_LAST], radius))
    jump = not cont  # the anchor moves to this step's point(s)
    travel = 0.0
    if cont:
        if rule == TRAVEL_PATH:
            travel = (state[A_LAST] + radius) * moved  # trapezoid of ∫ 2a dL
        # docs/model.md#travel-at-the-footprints-resolution: distance from the anchor
        old_p = (state[ANCHOR], state[ANCHOR + 1], state[ANCHOR + 2])
        old_q = (state[ANCHOR_PARTNER], state[ANCHOR_PARTNER + 1], state[ANCHOR_PARTNER + 2])
        d = max(_distance(point, old_p), _distance(q, old_q))
        jump = d >= 2.0 * max(state[A_ANCHOR], radius)
        if jump and rule == TRAVEL_FOOTPRINT:
            travel = (state[A_ANCHOR] + radius) * d
    else:
        state[PARTNER] = float(partner)
        state[S_MAX] = 0.0
        state[GROWING] = 0.0
    if jump:
        state[ANCHOR : ANCHOR + 3] = [float(point[0]), float(point[1]), float(point[2])]
        state[ANCHOR_PARTNER : ANCHOR_PARTNER + 3] = [float(q[0]), float(q[1]), float(q[2])]
        state[A_ANCHOR] = radius
    grow = 0.0
    if area > state[S_MAX]:
        if state[GROWING] != 1.0:  # first step of a growth run: freeze ΔV
            state[DV_RUN] = dv
            state[GROWING] = 1.0
        grow = area - state[S_MAX]
        state[S_MAX] = area
    else:
        state[GROWING] = 0.0
    state[OPEN] = 1.0
    state[A_LAST] = radius
    state[POINT : POINT + 3] = [float(point[0]), float(point[1]), float(point[2])]
    state[POINT_PARTNER : POINT_PARTNER + 3] = [float(q[0]), float(q[1]), float(q[2])]
    return FreshAreaStep(grow, travel, state[DV_RUN], not cont)


def travel_rule(name: str) -> int:
    """The kernel's rule argument for the travel rule ``name`` (:data:`TRAVEL_RULES`).

    Raises
    ------
    EngineError
        ``name`` is not ``"path"`` or ``"footprint"``.
    """
    rule = TRAVEL_RULES.get(name) if isinstance(name, str) else None
    if rule is None:
        raise EngineError(
            f"fresh-area law: fresh_travel = {name!r}; give 'path' or 'footprint' "
            "(docs/model.md#travel-at-the-footprints-resolution)"
        )
    return rule


def fresh_area_close(state: MutableSequence[float]) -> None:
    """Mark a separation: the contact did not touch this step (state updated in place).

    The episode is kept (S_max, last point, partner) so that a re-contact within 2a
    continues it (docs/model.md#contact-episodes); the growth run ends.
    """
    state[OPEN] = 0.0
    state[GROWING] = 0.0


def fresh_area_charge(k_s: float, step: FreshAreaStep, dv: float) -> float:
    """Charge the sphere gains from one step of one contact [C] (the partner loses it).

    Δq = k_s (ΔS_grow ΔV_run + ΔS_travel ΔV) (docs/model.md#charge-of-a-step), ``k_s``
    [C m⁻² V⁻¹], ``dv`` the ΔV at the start of the step [V]. Negating ΔV and ΔV_run (the
    partner's view of a pair) negates the result exactly in IEEE arithmetic.
    """
    return k_s * step.grow * step.dv_run + k_s * step.travel * dv


class FreshAreaTracker:
    """Episode states of all contacts, one per (sphere, partner) key.

    Per step: :meth:`begin_step`, one :meth:`step` per touching contact, then
    :meth:`end_step`, which closes every episode that was open and did not touch.
    A pair of spheres i, j has two keys, (i, j) and (j, i), each with both points
    (the sphere's own first), so both give the same fresh area, as two ranks would.
    ``fresh_travel`` names the travel rule (:data:`TRAVEL_RULES`: ``"path"``, the default,
    or ``"footprint"``, docs/model.md#travel-at-the-footprints-resolution).

    Raises
    ------
    EngineError
        An unknown ``fresh_travel``.
    """

    def __init__(self, fresh_travel: str = "path") -> None:
        self.states: dict[tuple[int, int], list[float]] = {}
        self._touched: set[tuple[int, int]] = set()
        self.rule = travel_rule(fresh_travel)
        """Travel rule passed to :func:`fresh_area_step` (:data:`TRAVEL_PATH` or
        :data:`TRAVEL_FOOTPRINT`)."""

    def begin_step(self) -> None:
        """Start a step: no contact has touched yet."""
        self._touched.clear()

    def step(
        self,
        sphere: int,
        partner: int,
        area: float,
        radius: float,
        point: Sequence[float],
        point_partner: Sequence[float] | None = None,
        dv: float = 0.0,
    ) -> FreshAreaStep:
        """Fresh area of the touching contact (sphere, partner) this step; see
        :func:`fresh_area_step` for the arguments and units."""
        key = (int(sphere), int(partner))
        state = self.states.setdefault(key, fresh_area_state())
        self._touched.add(key)
        return fresh_area_step(state, partner, area, radius, point, point_partner, dv, self.rule)

    def end_step(self) -> None:
        """Close the episodes that were open and did not touch in this step."""
        for key, state in self.states.items():
            if state[OPEN] == 1.0 and key not in self._touched:
                fresh_area_close(state)

    def forget(self, sphere: int, partner: int) -> None:
        """Drop a key's episode (e.g. the partner left the neighbour list)."""
        self.states.pop((int(sphere), int(partner)), None)

    def to_state(self) -> dict[str, list[list[float]] | list[list[int]]]:
        """Plain lists for a restart: ``keys`` (n, 2) int and ``states`` (n, STATE_SIZE)
        float, in key order (docs/model.md#restart-state)."""
        keys = sorted(self.states)
        return {
            "keys": [[k[0], k[1]] for k in keys],
            "states": [list(self.states[k]) for k in keys],
        }

    @classmethod
    def from_state(
        cls, data: Mapping[str, Iterable[Iterable[float]]], fresh_travel: str = "path"
    ) -> FreshAreaTracker:
        """Tracker rebuilt from :meth:`to_state` (e.g. after a JSON round trip), with the
        travel rule ``fresh_travel`` (the rule is not part of the state).

        Raises
        ------
        EngineError
            Keys and states of different lengths, or a state of the wrong size.
        """
        keys = [tuple(int(v) for v in k) for k in data["keys"]]
        states = [[float(v) for v in s] for s in data["states"]]
        if len(keys) != len(states) or any(len(k) != 2 for k in keys):
            raise EngineError(
                f"fresh-area restart state: {len(keys)} keys of (sphere, partner) for "
                f"{len(states)} states; write it with FreshAreaTracker.to_state()"
            )
        tracker = cls(fresh_travel)
        for key, state in zip(keys, states, strict=True):
            if len(state) != STATE_SIZE:
                raise EngineError(
                    f"fresh-area restart state of key {key}: {len(state)} entries, expected "
                    f"{STATE_SIZE} (STATE_FIELDS); write it with FreshAreaTracker.to_state()"
                )
            tracker.states[(key[0], key[1])] = state
        return tracker
