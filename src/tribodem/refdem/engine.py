"""The reference DEM engine: multi-sphere clumps, Hertz-Mindlin contacts, mesh walls,
condenser charging; vectorised numpy (SI units).

:class:`Simulation` coordinates modules with one job each:

- :mod:`~tribodem.refdem.integrator`: the clumps' state and velocity-Verlet step;
- :mod:`~tribodem.refdem.neighbors`: candidate lists and when to rebuild them;
- :mod:`~tribodem.refdem.pair_contacts`, :mod:`~tribodem.refdem.wall_contacts`: the
  sphere-sphere and sphere-wall contacts, their tangential histories and forces
  (:mod:`~tribodem.refdem.contact`, constants from :mod:`~tribodem.refdem.type_tables`);
- :mod:`~tribodem.refdem.wallset`: the wall meshes and their motion;
- :mod:`~tribodem.refdem.charge_inputs`: the contacts handed to the charge model
  (:mod:`~tribodem.refdem.charging`).

One :meth:`Simulation.step` follows LIGGGHTS 3.8's Verlet order with one
``fix multisphere``:

1. initial integrate: v_cm += dt/2 F/M, x_cm += dt v_cm, L += dt/2 T,
   quaternion by Richardson iteration (:func:`tribodem.refdem.rigid.richardson`);
   primary spheres are placed at x_cm + R e and moved with v_cm + ω × (R e);
   rotating walls turn by ω_wall dt; the lists are rebuilt where a sphere moved too far;
2. sphere-sphere and sphere-wall forces with the half-step velocities, then the charge
   model (``post_force``);
3. final integrate: forces and torques summed on the bodies (+ M g),
   v_cm += dt/2 F/M, L += dt/2 T, ω from L.

The charge and collision counters behave like ``fix tribocharge``
(:mod:`tribodem.refdem.charging`). The engine has no restart files, so the charge
model's episode state lives only in memory.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from tribodem.errors import EngineError
from tribodem.refdem.charge_inputs import ChargeInputs
from tribodem.refdem.charging import ChargeTracker
from tribodem.refdem.integrator import RigidBodies, per_sphere
from tribodem.refdem.pair_contacts import PairContacts
from tribodem.refdem.scene import Scene
from tribodem.refdem.type_tables import type_tables
from tribodem.refdem.wall_contacts import WallContactList
from tribodem.refdem.wallset import WallSet

__all__ = ["Simulation"]

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]


class _BodyState:
    """Attribute of a :class:`Simulation` that is the same-named array of its
    :class:`~tribodem.refdem.integrator.RigidBodies` (``sim.xcm`` is ``sim.bodies.xcm``;
    assigning it assigns the bodies' array)."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, sim: Simulation, owner: type | None = None) -> NDArray[Any]:
        return getattr(sim.bodies, self.name)

    def __set__(self, sim: Simulation, value: NDArray[Any]) -> None:
        setattr(sim.bodies, self.name, value)


class Simulation:
    """Integrates a :class:`~tribodem.refdem.scene.Scene`.

    Parameters
    ----------
    scene : Scene
        Bodies, materials, walls and charge model.
    skin : float, optional
        Neighbour-list skin [m]; default half the smallest sphere radius.
    charging : bool
        Track charge from the start (else call :meth:`start_charging`).

    Attributes
    ----------
    bodies : RigidBodies
        The clumps' state (its arrays are also offered here: ``xcm``, ``vcm``, ``quat``,
        ``rot``, ``angmom``, ``omega``, ``fcm``, ``tcm``, ``mass``, ``moments``, ``body``,
        ``x``, ``v``).
    walls : WallSet
        The wall meshes.
    pairs, wall_list : PairContacts, WallContactList
        The contact lists.
    tracker : ChargeTracker or None
        The charge model (None without ``Scene.charge``).
    """

    def __init__(self, scene: Scene, skin: float | None = None, charging: bool = True) -> None:
        scene.validate()
        self.scene = scene
        self.dt = float(scene.timestep)
        self.bodies = RigidBodies(scene)
        b = self.bodies
        self.radius = per_sphere(scene, "radii")
        self.atom_type = per_sphere(scene, "atom_type")
        self.nspheres = int(self.radius.size)
        self.skin = float(skin) if skin is not None else 0.5 * float(self.radius.min())
        self.gravity = np.asarray(scene.gravity, dtype=float)
        self.step_count = 0
        self.time = 0.0

        self.tables = type_tables(scene)
        self.walls = WallSet(scene.walls)
        args = (self.radius, self.atom_type, b.body, b.mass, self.tables, self.skin)
        self.pairs = PairContacts(*args)
        self.wall_list = WallContactList(self.walls, *args)

        ch = scene.charge
        self.tracker: ChargeTracker | None = None
        self._inputs: ChargeInputs | None = None
        if ch is not None:
            wall_phi = np.array([w.work_function for w in scene.walls], dtype=float)
            self.tracker = ChargeTracker(
                ch,
                per_sphere(scene, "a_sp"),
                per_sphere(scene, "work_function"),
                wall_phi,
                scene.charge_initial,
                self.dt,
            )
            self._inputs = ChargeInputs(
                self.tracker, self.radius, self.atom_type, b.body, self.tables, self.walls
            )
        self.charging = bool(charging) and self.tracker is not None
        self._rebuild_pairs()
        self.wall_list.rebuild(b.x)
        self._forces(update_history=False)

    # ------------------------------------------------------------------ control
    def start_charging(self) -> None:
        """Begin tracking collisions and moving charge from the next step on."""
        if self.tracker is None:
            raise EngineError("reference scene has no charge model; set Scene.charge")
        self.charging = True

    def set_body_state(
        self, body: int, position: Array, velocity: Array, omega: Array | None = None
    ) -> None:
        """Reset one body's centre of mass, velocity and angular velocity (LIGGGHTS ``set``)."""
        self.bodies.set_state(body, position, velocity, omega)
        self._check_lists()

    def set_wall_rotation(self, angular_velocity: float, mesh: int = 0) -> None:
        """Set the rotation rate of wall ``mesh`` [rad/s]."""
        self.walls.omega[mesh] = float(angular_velocity)

    # ------------------------------------------------------------------ step
    def step(self, n: int = 1) -> None:
        """Advance ``n`` timesteps."""
        b, dt = self.bodies, self.dt
        for _ in range(n):
            b.initial_integrate(dt)
            self.walls.advance(dt)
            self.step_count += 1
            self.time += dt
            self._check_lists()
            self._forces(update_history=True)
            b.final_integrate(dt)
        b.v = b.sphere_velocities()

    def _rebuild_pairs(self) -> None:
        keys = self.pairs.rebuild(self.bodies.x)
        if self.tracker is not None:
            self.tracker.remap_pairs(keys)

    def _check_lists(self) -> None:
        x = self.bodies.x
        if self.pairs.stale(x):
            self._rebuild_pairs()
        if self.wall_list.stale(x):
            self.wall_list.rebuild(x)

    def _forces(self, update_history: bool = True) -> None:
        """Contact forces at the current positions and half-step velocities, the charge
        model's step (``update_history`` False: the setup evaluation, no history, no
        charge), and the sums on the bodies."""
        b = self.bodies
        omega_s = b.omega[b.body]
        inputs = self._inputs if self.charging and update_history else None
        if inputs is not None:
            inputs.tracker.begin_step()
        tp = self.pairs.forces(b.x, b.v, omega_s, self.dt, update_history)
        if inputs is not None:
            inputs.add_pairs(self.pairs, tp, b.rot, omega_s)
        tw = self.wall_list.forces(b.x, b.v, omega_s, self.dt, update_history)
        if inputs is not None:
            inputs.add_walls(tw, b.rot, omega_s, b.x)
            inputs.tracker.end_step()
        spheres, forces, torques = [], [], []
        if tp.forces is not None:
            spheres += [tp.i, tp.j]
            forces += [tp.forces.force_i, -tp.forces.force_i]
            torques += [tp.forces.torque_i, tp.forces.torque_j]
        if tw is not None:
            spheres.append(tw.sphere)
            forces.append(tw.force)
            torques.append(tw.torque)
        b.sum_forces(spheres, forces, torques, self.gravity)

    # ------------------------------------------------------------------ observables
    def sphere_velocities(self) -> Array:
        """Primary-sphere velocities v_cm + ω × (R e) (n, 3) [m/s]."""
        return self.bodies.sphere_velocities()

    def max_sphere_speed(self) -> float:
        """Largest primary-sphere speed [m/s] (the settling criterion)."""
        return self.bodies.max_sphere_speed()

    def kinetic_energy(self) -> tuple[float, float]:
        """Translational and rotational kinetic energy of all bodies [J]."""
        return self.bodies.kinetic_energy()

    def charges(self) -> Array:
        """Primary-sphere charges (n,) [C] (zeros without a charge model)."""
        return np.zeros(self.nspheres) if self.tracker is None else self.tracker.q.copy()

    @property
    def rebuilds(self) -> int:
        """Sphere-sphere list builds so far."""
        return self.pairs.rebuilds

    @property
    def wall_rebuilds(self) -> int:
        """Sphere-wall list builds so far."""
        return self.wall_list.rebuilds

    @property
    def pair_i(self) -> IntArray:
        """First sphere of each sphere-sphere candidate."""
        return self.pairs.i

    @property
    def pair_j(self) -> IntArray:
        """Second sphere of each sphere-sphere candidate."""
        return self.pairs.j

    @property
    def surface_angle(self) -> Array:
        """Ω_wall t of each static mesh with a surface angular velocity [rad]."""
        return self.walls.surface_angle

    # the bodies' state as attributes of the simulation (RigidBodies documents them)
    body = _BodyState()
    mass = _BodyState()
    moments = _BodyState()
    xcm = _BodyState()
    vcm = _BodyState()
    quat = _BodyState()
    rot = _BodyState()
    angmom = _BodyState()
    omega = _BodyState()
    fcm = _BodyState()
    tcm = _BodyState()
    x = _BodyState()
    v = _BodyState()
