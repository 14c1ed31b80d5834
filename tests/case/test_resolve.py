"""Derived quantities: timestep in seconds and its stable limit, fill, geometry, TOML round trip."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from tribodem.case import case_to_toml, load_case, loads_case, resolve_case
from tribodem.case.resolve import MAX_FILL, RAYLEIGH_LIMIT
from tribodem.errors import CaseError
from tribodem.physics.hertz import rayleigh_time


def test_single_sphere_kind_uses_the_volume_equivalent_sphere(
    write_case, particle_stl, ellipsoid_axes
):
    res = resolve_case(load_case(write_case()))
    g = res.kinds[0].geometry
    mesh = trimesh.load(particle_stl)
    assert g.descriptors.volume == pytest.approx(mesh.volume, rel=1e-9, abs=0)
    assert g.spheres.shape == (1, 4)
    assert g.spheres[0, 3] == pytest.approx(
        (6 * mesh.volume / math.pi) ** (1 / 3) / 2, rel=1e-9, abs=0
    )
    assert np.allclose(g.spheres[0, :3], 0.0)
    assert g.a_sp == pytest.approx(mesh.area, rel=1e-9, abs=0)  # A_sp = A_p for one sphere
    assert res.kinds[0].mass == pytest.approx(1500.0 * mesh.volume, rel=1e-9, abs=0)
    # the polyhedron's inertia, here close to the solid ellipsoid's m (b² + c²)/5
    _, b, c = ellipsoid_axes
    ixx = res.kinds[0].mass * (b * b + c * c) / 5
    assert res.kinds[0].inertia[0, 0] == pytest.approx(ixx, rel=0.05, abs=0)


def test_rayleigh_fraction_becomes_seconds(write_case):
    res = resolve_case(load_case(write_case(extra='timestep = "0.12 rayleigh"\n')))
    g = res.kinds[0].geometry
    t_r = rayleigh_time(g.r_min, 1500.0, 8.7e9 * 1e-3, 0.3)
    assert res.rayleigh_time == pytest.approx(t_r, rel=1e-12, abs=0)
    assert res.timestep == pytest.approx(0.12 * t_r, rel=1e-12, abs=0)
    assert res.dump_steps == round(0.05 / res.timestep)
    assert res.settle_min_time == pytest.approx(math.sqrt(2 * 3e-3 / 9.81), rel=1e-6, abs=0)


def test_timestep_above_the_limit_is_refused_unless_forced(write_case):
    res = resolve_case(load_case(write_case()))
    too_big = 1.5 * RAYLEIGH_LIMIT * res.rayleigh_time
    with pytest.raises(CaseError) as info:
        resolve_case(load_case(write_case(extra=f"timestep = {too_big!r}\n")))
    msg = str(info.value)
    assert "above the stable limit" in msg and "--force" in msg and "[run] timestep" in msg
    forced = resolve_case(
        load_case(write_case(extra=f"timestep = {too_big!r}\nforce_timestep = true\n"))
    )
    assert forced.timestep == too_big


def test_a_fill_that_cannot_fit_is_refused(write_case):
    res = resolve_case(load_case(write_case()))
    per = res.kinds[0].geometry.descriptors.volume / res.drum_mesh.volume
    count = math.ceil(MAX_FILL / per) + 1
    with pytest.raises(CaseError, match=r"fill ratio 0\.5\d* .* cannot fit"):
        resolve_case(load_case(write_case(), overrides=[f"particles.count={count}"]))


def test_a_particle_larger_than_the_drum_is_refused(write_case):
    with pytest.raises(CaseError, match="does not fit a drum"):
        resolve_case(load_case(write_case(particles="scale = 10.0")))


def test_impossible_triangle_count(write_case):
    with pytest.raises(CaseError, match=r"\[drum\] triangles = 502: .*nearby possible counts"):
        resolve_case(load_case(write_case(extra="\n[drum]\ntriangles = 502\n")))


def test_resolved_toml_reloads_to_the_same_case(write_case, tmp_path):
    case = load_case(write_case(), overrides=["drum.rpm=12.5", "run.timestep=2e-7"])
    text = case_to_toml(case)
    again = loads_case(text, source="resolved", base_dir=tmp_path)
    assert again.particles == case.particles and again.drum == case.drum
    assert again.charge == case.charge and again.run == case.run
    assert "# override: --set drum.rpm=12.5" in text


def test_sphere_tree_fits_are_cached_exactly(write_case):
    from tribodem.case.geometry import cache_dir

    fit = ["particles.spheres=4", "particles.sphere_fit=cover", "particles.sphere_seeds=300"]
    first = resolve_case(load_case(write_case(), overrides=fit))
    files = list(cache_dir().glob("*.npy"))
    assert len(files) == 1
    again = resolve_case(load_case(write_case(), overrides=fit))
    assert np.array_equal(first.kinds[0].geometry.spheres, again.kinds[0].geometry.spheres)
    assert first.kinds[0].geometry.spheres.shape == (4, 4)
    fresh = resolve_case(load_case(write_case(), overrides=fit), use_cache=False)
    assert np.array_equal(first.kinds[0].geometry.spheres, fresh.kinds[0].geometry.spheres)
    resolve_case(load_case(write_case(), overrides=[*fit, "particles.sphere_seeds=400"]))
    assert len(list(cache_dir().glob("*.npy"))) == 2  # another parameter, another fit


def test_sphere_min_radius_reaches_the_fit(write_case):
    """particles.sphere_min_radius bounds the volume fit's radii (fraction of D_v).

    The test ellipsoid (semi-axes 120, 100, 80 um) has D_v = 197.3 um and an inscribed
    radius of 80 um, so a floor of 0.2 D_v = 39.5 um is below the thin-particle cap
    (half the inscribed radius, 40 um) and applies as given.
    """
    base = ["particles.spheres=6", "particles.sphere_seeds=400"]
    radii = {}
    for floor in (0.02, 0.2):
        over = [*base, f"particles.sphere_min_radius={floor}"]
        geo = resolve_case(load_case(write_case(), overrides=over)).kinds[0].geometry
        radii[floor] = geo.spheres[:, 3]
        d_v = (6.0 * geo.mesh.volume / np.pi) ** (1.0 / 3.0)
    assert d_v == pytest.approx(2.0 * (1.2e-4 * 1.0e-4 * 0.8e-4) ** (1 / 3), rel=2e-2, abs=0)
    assert radii[0.2].min() >= 0.2 * d_v * (1.0 - 1e-6)
    assert radii[0.02].min() < radii[0.2].min()


def test_output_intervals_fit_liggghts_32_bit_ints(write_case):
    """A restart interval far beyond the run (100 s at the real modulus: ~3e9 steps) once
    overflowed LIGGGHTS' int and silenced every thermo row and dump; it is now clamped to
    the rotation rounded up to a whole number of dumps."""
    from tribodem.case.resolve import INT32_MAX

    over = [
        "run.stiffness_scale=1",
        "run.restart_interval=100",
        "run.duration=0.01",
        "run.dump_interval=0.005",
    ]
    res = resolve_case(load_case(write_case(), overrides=over))
    assert res.steps(100.0) > INT32_MAX  # the interval asked for does not fit
    d = res.dump_steps
    assert res.restart_steps == d * -(-res.rotate_steps // d) < res.rotate_steps + d
    assert res.dump_steps <= INT32_MAX


def test_run_longer_than_liggghts_can_count_is_refused(write_case):
    over = ["run.stiffness_scale=1", "run.duration=1000"]
    with pytest.raises(CaseError, match=r"duration = 1000 s: .* more than LIGGGHTS runs"):
        resolve_case(load_case(write_case(), overrides=over))


def test_drum_segments_choose_the_layout_of_a_long_drum(write_case):
    # 1,260 = 2·n·(k+1) allows n = 315, k = 1 (the default: the largest n, slivers for a
    # long drum) and n = 126, k = 4 (square-ish quads): [drum] segments picks the latter
    extra = "\n[drum]\ntriangles = 1260\n"
    default = resolve_case(load_case(write_case(extra=extra)))
    assert (default.drum_mesh.segments, default.drum_mesh.rings) == (315, 1)
    chosen = resolve_case(load_case(write_case(extra=extra + "segments = 126\n")))
    assert (chosen.drum_mesh.segments, chosen.drum_mesh.rings) == (126, 4)
    assert len(chosen.drum_mesh.mesh.faces) == 1260
    with pytest.raises(
        CaseError, match=r"\[drum\] triangles = 1260, segments = 100: .*100 segments"
    ):
        resolve_case(load_case(write_case(extra=extra + "segments = 100\n")))
