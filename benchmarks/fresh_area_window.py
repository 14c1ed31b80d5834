"""The fresh-area budget of the reference engine over a window of steady drum flow.

Takes a LIGGGHTS run's dump at rotation time T0 (bed, velocities, charges; tangential
histories restart at zero, the episode memory starts empty), turns the mesh to its angle
at T0, and rotates with the fresh-area law for SPAN seconds, writing the budget every
EVERY seconds to OUT/budget.jsonl (the first step's all-new contacts are subtracted later
by differencing snapshots).

usage: fresh_area_window.py LIGGGHTS_RUN DUMP_STEP SPAN EVERY OUT
"""

import json
import sys
import time
from pathlib import Path

import numpy as np

import tribodem.refdem.case_scene as cs
from tribodem.analysis.dump import iter_dump_frames
from tribodem.case import load_case, resolve_case
from tribodem.refdem.engine import Simulation

try:
    from tribodem.engine.reference import SKIN_FACTOR
except ImportError:  # before the engine interface (issue 17 item 4)
    from tribodem.refdem.run import SKIN_FACTOR

run, step0, span, every, out = (
    Path(sys.argv[1]),
    int(sys.argv[2]),
    float(sys.argv[3]),
    float(sys.argv[4]),
    Path(sys.argv[5]),
)
out.mkdir(parents=True, exist_ok=True)
man = json.loads((run / "run.json").read_text())
start = int(man["charge_start_step"])
res = resolve_case(load_case(run / "case.toml"), check=False)
c = res.case
assert c.charge.law == "fresh_area", c.charge.law
frame = next(iter_dump_frames([run / f"post/dump.{step0}.txt"]))
im, ii = frame.columns.index("mol"), frame.columns.index("id")
if (frame.data[:, im] < 0).all():  # LIGGGHTS writes mol -1 for single spheres: one body each
    frame.data[:, im] = frame.data[:, ii]

# the base scene only supplies templates, walls and materials (the dump gives the bodies'
# state); the reference insertion places only 298 of 300 with the case seed: skip it
cs.insert_bodies = lambda shapes, *a, **k: np.zeros((len(shapes), 3))
scene = cs.scene_from_dump(res, frame)
order = np.lexsort((frame.ints("id"), frame.ints("mol")))
scene.charge_initial = np.asarray(frame["f_tribo[1]"], dtype=float)[order]
r_min = min(float(k.geometry.spheres[:, 3].min()) for k in res.kinds)
sim = Simulation(scene, skin=SKIN_FACTOR * r_min, charging=False)
sim.step_count, sim.time = frame.step, frame.step * sim.dt
t0 = (step0 - start) * sim.dt
sim.walls.advance(t0)  # the mesh's angle at T0 (it turns from the charge start)
sim.start_charging()
q0 = float(sim.tracker.q.sum())
n_every = max(1, round(every / sim.dt))
n_total = round(span / sim.dt)
fh = open(out / "budget.jsonl", "w")
wall0 = time.monotonic()


def snap():
    tr = sim.tracker
    d = tr.fresh_area_budget()
    d.update(
        step=sim.step_count,
        rotation_time=(sim.step_count - start) * sim.dt,
        window_time=(sim.step_count - step0) * sim.dt,
        particle_charge=float(tr.q.sum()),
        particle_charge_start=q0,
        gv=tr.global_vector(),
        wall_clock=time.monotonic() - wall0,
        stiffness_scale=c.run.stiffness_scale,
        t0=t0,
        source=str(run),
        dump_step=step0,
    )
    fh.write(json.dumps(d) + "\n")
    fh.flush()


sim.step(1)
snap()
done = 1
while done < n_total:
    k = min(n_every - (done % n_every), n_total - done)
    sim.step(k)
    done += k
    snap()
print("done", done, "steps", time.monotonic() - wall0, "s")
