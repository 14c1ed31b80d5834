"""Run Debian's LIGGGHTS on one template: it must see our mass properties.

LIGGGHTS prints, for a template given ``mass ... inertia_tensor ... use_density``,
the principal moments and axes it diagonalised from our six numbers. With
products of inertia passed as tensor elements (I_xy = −∫ρ x y dV, as
``MassProperties.inertia`` holds them) they equal the polyhedron's; with the
opposite sign they would not: this pins the convention.
"""

from __future__ import annotations

import re
import shutil
import subprocess

import numpy as np
import pytest
import trimesh

from tribodem.mesh.mass import mass_properties
from tribodem.spheretree import build_sphere_tree, write_liggghts_template

pytestmark = pytest.mark.liggghts

DECK = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region domain block -0.002 0.002 -0.002 0.002 -0.002 0.002 units box
create_box 1 domain
neighbor 0.0001 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 1e7
fix m2 all property/global poissonsRatio peratomtype 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-7
fix pts1 all particletemplate/multisphere 15485863 atom_type 1 density constant 1500 {args}
fix pdd1 all particledistribution/discrete 32452843 1 pts1 1.0
region ins block -0.001 0.001 -0.001 0.001 -0.001 0.001 units box
fix ins all insert/pack seed 32452867 distributiontemplate pdd1 insert_every once \
overlapcheck yes all_in yes vel constant 0 0 0 region ins particles_in_region 1
fix integr all multisphere
run 1
"""


def _run(tmp_path, args: str) -> tuple[np.ndarray, np.ndarray, str]:
    (tmp_path / "in.test").write_text(DECK.format(args=args))
    proc = subprocess.run(
        ["liggghts", "-in", "in.test"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    log = (tmp_path / "log.liggghts").read_text()
    assert proc.returncode == 0, proc.stdout[-2000:]
    num = r"([-+0-9.eE]+)"
    moments = np.array(
        re.search(rf"Principal moments of inertia_: {num}, {num}, {num}", log).groups(), dtype=float
    )
    axes = np.array(re.findall(rf"Eigenvector: {num}, {num}, {num}", log), dtype=float)
    return moments, axes, log


@pytest.mark.skipif(shutil.which("liggghts") is None, reason="Debian's liggghts not installed")
def test_liggghts_sees_polyhedron_inertia(tmp_path):
    box = trimesh.creation.box((4e-4, 2e-4, 1e-4))  # distinct moments, then rotated:
    box.apply_transform(trimesh.transformations.rotation_matrix(0.6, [1, 2, 3]))
    box.apply_translation([1e-4, -2e-4, 3e-5])  # all six components non-zero
    tree = build_sphere_tree(box, 4, seeds=400, volume_samples_count=8000)
    info = write_liggghts_template(tree, tmp_path / "p.spheres", density=1500.0)
    mp = mass_properties(box.vertices, box.faces, density=1500.0)
    moments, axes, log = _run(
        tmp_path, info.fix_arguments(ntry=10000).replace(str(tmp_path / "p.spheres"), "p.spheres")
    )
    assert "inserted 1 particle templates" in log
    assert np.allclose(moments, mp.principal_moments, rtol=1e-5)  # printed with %e
    for k in range(3):  # each LIGGGHTS axis is ours up to sign
        assert abs(abs(axes[k] @ mp.principal_axes[:, k]) - 1.0) < 1e-5
    # the other sign convention gives other axes: the test can tell them apart
    flipped = list(info.inertia)
    flipped[1], flipped[2], flipped[4] = -flipped[1], -flipped[2], -flipped[4]
    wrong = info.fix_arguments(ntry=10000).replace(str(tmp_path / "p.spheres"), "p.spheres")
    wrong = wrong.replace(
        " ".join(repr(x) for x in info.inertia), " ".join(repr(x) for x in flipped)
    )
    _, axes_w, _ = _run(tmp_path, wrong)
    assert max(abs(abs(axes_w[k] @ mp.principal_axes[:, k]) - 1.0) for k in range(3)) > 1e-2
