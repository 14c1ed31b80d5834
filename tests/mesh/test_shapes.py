"""Shape generator (issue 2 item 6): targets met, valid meshes, irregular, seeded.

Every descriptor is re-measured independently of the generator: volume and
area by trimesh, D_max by brute force over all vertex pairs (scipy pdist).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import trimesh
from scipy.spatial.distance import pdist

from tribodem.cli import main
from tribodem.errors import ShapeError
from tribodem.mesh.shape_sphere import geodesic_sphere
from tribodem.mesh.shapes import PRESETS, ShapeTarget, make_shape

IRREGULAR = [name for name in PRESETS if name != "sphere"]
EXACT = 1e-6  # issue 2: D_max and volume exact to 1e-6 relative
AREA_TOL = 1e-3  # documented by make_shape; issue 2 asks for 3 %
_CACHE: dict[tuple[str, int], trimesh.Trimesh] = {}


def shape(name: str, seed: int = 0) -> trimesh.Trimesh:
    """make_shape with a per-session cache (each shape costs ~0.3 s)."""
    if (name, seed) not in _CACHE:
        _CACHE[name, seed] = make_shape(name, seed=seed)
    return _CACHE[name, seed]


def brute_dmax(mesh: trimesh.Trimesh) -> float:
    return float(pdist(mesh.vertices).max())


def point_asymmetry(mesh: trimesh.Trimesh) -> float:
    """max_w |h(w) − h(−w)| / D_v of the support function h about the centre of mass.

    Zero for every centrally symmetric body (ellipsoids and superquadrics of any
    pose are symmetric about their centroid).
    """
    w, _ = geodesic_sphere(8)
    v = mesh.vertices - mesh.center_mass
    h_plus, h_minus = (v @ w.T).max(axis=0), (-v @ w.T).max(axis=0)
    dv = (6.0 * mesh.volume / math.pi) ** (1.0 / 3.0)
    return float(np.abs(h_plus - h_minus).max() / dv)


def quadric_residual(mesh: trimesh.Trimesh) -> float:
    """RMS relative radial misfit of the least-squares quadric x^T A x + b·x = 1.

    For a small misfit δr/r the algebraic residual is ≈ 2 δr/r, hence the /2.
    """
    x, y, z = (mesh.vertices - mesh.center_mass).T
    m = np.column_stack([x * x, y * y, z * z, x * y, y * z, x * z, x, y, z])
    q, *_ = np.linalg.lstsq(m, np.ones(len(x)), rcond=None)
    return float(np.sqrt(np.mean((m @ q - 1.0) ** 2)) / 2.0)


@pytest.mark.parametrize("name", list(PRESETS))
def test_preset_hits_targets(name: str) -> None:
    mesh, target = shape(name), PRESETS[name]
    assert mesh.volume == pytest.approx(target.volume, rel=EXACT, abs=0)
    assert brute_dmax(mesh) == pytest.approx(target.dmax, rel=EXACT, abs=0)
    assert mesh.area == pytest.approx(target.area, rel=AREA_TOL, abs=0)


@pytest.mark.parametrize("name", list(PRESETS))
def test_preset_is_valid_closed_mesh(name: str) -> None:
    mesh = shape(name)
    assert len(mesh.faces) <= 5000
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert mesh.volume > 0  # outward normals
    assert mesh.area_faces.min() > 1e-6 * mesh.area / len(mesh.faces)  # no degenerate faces
    assert len(np.unique(mesh.vertices, axis=0)) == len(mesh.vertices)
    # centred on the centre of mass, principal axes along x, y, z, ascending moments
    size = brute_dmax(mesh)
    assert np.abs(mesh.center_mass).max() < 1e-12 * size
    inertia = mesh.moment_inertia
    off = inertia - np.diag(np.diag(inertia))
    assert np.abs(off).max() < 1e-9 * np.abs(inertia).max()
    assert np.all(np.diff(np.diag(inertia)) >= -1e-12 * inertia.max())


def test_presets_match_paper_tables() -> None:
    """Implied D_32 and ζ agree with the printed ones (3 digits; dv-I excepted)."""
    for name in IRREGULAR:
        t = PRESETS[name]
        if name != "pei2015-dv-I":  # the paper's row is inconsistent (6V/A = 3.24e-4 m)
            assert t.implied_d32 == pytest.approx(t.d32, rel=0.006, abs=0)
        if t.sphericity is not None:
            assert t.implied_sphericity == pytest.approx(t.sphericity, abs=0.004)
    dv1 = PRESETS["pei2015-dv-I"]
    assert dv1.implied_d32 / dv1.d32 - 1 > 0.02  # printed D_32 3.16e-4 m vs 6 V / A


def test_sphere_preset_is_the_ball_of_0_4_mm() -> None:
    mesh = shape("sphere")
    d = 4e-4
    assert mesh.volume == pytest.approx(math.pi / 6 * d**3, rel=1e-12, abs=0)
    r = np.linalg.norm(mesh.vertices, axis=1)
    assert r.max() - r.min() < 1e-12 * r.max()  # all vertices on one sphere
    assert brute_dmax(mesh) == pytest.approx(2 * r.max(), rel=1e-14, abs=0)
    # inscribed polyhedron with the ball's volume: slightly larger circumradius
    assert 0 < brute_dmax(mesh) / d - 1 < 1e-3
    assert mesh.area == pytest.approx(math.pi * d**2, rel=2e-3, abs=0)
    again = make_shape(PRESETS["sphere"], seed=5)  # the preset's target, any seed
    assert np.array_equal(again.vertices, mesh.vertices)


@pytest.mark.parametrize("name", IRREGULAR)
def test_preset_is_irregular(name: str) -> None:
    mesh = shape(name)
    assert point_asymmetry(mesh) > 0.02  # neither an ellipsoid nor a superquadric
    assert quadric_residual(mesh) > 0.01  # not an ellipsoid: ≥ 1 % radial misfit


def test_irregularity_measures_vanish_on_controls() -> None:
    """The two measures are ~0 on a rotated ellipsoid and on a superquadric."""
    u, faces = geodesic_sphere(15)
    rot, _ = np.linalg.qr(np.random.default_rng(3).normal(size=(3, 3)))
    ellipsoid = trimesh.Trimesh((u * [1.0, 0.8, 0.6]) @ rot + 2.0, faces, process=False)
    assert point_asymmetry(ellipsoid) < 1e-12
    assert quadric_residual(ellipsoid) < 1e-12
    p = 4.0
    r = (np.abs(u) ** p).sum(axis=1) ** (-1.0 / p)
    superquadric = trimesh.Trimesh(u * r[:, None] * [1.0, 0.7, 0.5], faces, process=False)
    assert point_asymmetry(superquadric) < 1e-12


@pytest.mark.parametrize("name", ["pei2015-dmax-I", "pei2015-dv-IV"])
def test_seed_determinism(name: str) -> None:
    a, b = make_shape(name, seed=7), shape(name, seed=7)
    assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)
    other = shape(name, seed=8)
    size = PRESETS[name].dmax
    assert np.abs(other.vertices - a.vertices).max() > 0.05 * size
    assert other.volume == pytest.approx(a.volume, rel=EXACT, abs=0)  # same targets, new shape


def test_custom_targets() -> None:
    dmax, volume = 5e-4, 2.0e-11
    a_ball = math.pi ** (1 / 3) * (6 * volume) ** (2 / 3)
    targets = {"dmax": dmax, "volume": volume, "area": 1.06 * a_ball}
    mesh = make_shape(targets, seed=2)
    assert mesh.volume == pytest.approx(volume, rel=EXACT, abs=0)
    assert brute_dmax(mesh) == pytest.approx(dmax, rel=EXACT, abs=0)
    assert mesh.area == pytest.approx(1.06 * a_ball, rel=AREA_TOL, abs=0)
    same = make_shape(ShapeTarget(**targets), seed=2)
    assert np.array_equal(same.vertices, mesh.vertices)


@pytest.mark.parametrize(
    ("targets", "match"),
    [
        ({"dmax": 3.0e-4, "volume": 1.84e-11, "area": 3.6e-7}, "must exceed D_v"),
        ({"dmax": 4.0e-4, "volume": 1.84e-11, "area": 3.3e-7}, "area of the ball"),
        ({"dmax": -4.0e-4, "volume": 1.84e-11, "area": 3.6e-7}, "dmax"),
        ({"dmax": 4.0e-4, "volume": float("nan"), "area": 3.6e-7}, "volume"),
        ({"dmax": 4.0e-4, "volume": 1.84e-11}, "need exactly the keys"),
        ({"dmax": 4.0e-4, "volume": 1.84e-11, "area": 3.6e-7, "d32": 1.0}, "need exactly"),
        # outside the family's reach: say which way to move
        ({"dmax": 4.415e-4, "volume": 1.84e-11, "area": 3.39e-7}, "raise area or lower dmax"),
        ({"dmax": 9.8e-4, "volume": 1.84e-11, "area": 4.8e-7}, "lower dmax"),
        ({"dmax": 3.2762e-4, "volume": 1.84e-11, "area": 3.4e-7}, "raise dmax to at least"),
    ],
)
def test_impossible_targets(targets: dict, match: str) -> None:
    with pytest.raises(ShapeError, match=match):
        make_shape(targets)


def test_too_rough_for_elongation() -> None:
    """ψ = 0.85 at D_max/D_v = 1.02: far rougher than compact members reach."""
    volume = 1.84e-11
    dv = (6 * volume / math.pi) ** (1 / 3)
    a_ball = math.pi * dv**2
    with pytest.raises(ShapeError, match=r"too rough.*lower area or raise dmax"):
        make_shape({"dmax": 1.02 * dv, "volume": volume, "area": a_ball / 0.85})


@pytest.mark.parametrize("bad", ["pei2015-dmax-V", "", 3.5])
def test_bad_names(bad: object) -> None:
    with pytest.raises(ShapeError):
        make_shape(bad)  # type: ignore[arg-type]


@pytest.mark.parametrize("seed", [-1, 1.5, True, "0"])
def test_bad_seed(seed: object) -> None:
    """Seeds must be non-negative integers (np.random.default_rng would accept some others)."""
    with pytest.raises(ShapeError, match="seed"):
        make_shape("pei2015-dmax-II", seed=seed)  # type: ignore[arg-type]


def test_cli_json_and_file(tmp_path, capsys) -> None:
    out = tmp_path / "p.stl"
    assert main(["shape", "pei2015-dmax-II", "--seed", "1", "-o", str(out), "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    target = PRESETS["pei2015-dmax-II"]
    assert rec["target"]["volume"] == target.volume and rec["target"]["d_max"] == target.dmax
    assert abs(rec["rel_error"]["volume"]) < EXACT and abs(rec["rel_error"]["d_max"]) < EXACT
    assert abs(rec["rel_error"]["area"]) < AREA_TOL
    assert rec["triangles"] <= 5000 and rec["watertight"] is True
    # The file, read back independently (binary STL stores float32: ~1e-7).
    back = trimesh.load(out, force="mesh")
    assert back.is_watertight
    assert back.volume == pytest.approx(target.volume, rel=1e-6, abs=0)
    assert float(pdist(back.vertices).max()) == pytest.approx(target.dmax, rel=1e-6, abs=0)
    assert rec["achieved"]["area"] == pytest.approx(back.area, rel=1e-6, abs=0)


def test_cli_refuses_overwrite_and_formats(tmp_path, capsys) -> None:
    out = tmp_path / "p.obj"
    out.write_text("keep")
    assert main(["shape", "pei2015-dv-I", "-o", str(out)]) != 0
    assert "--force" in capsys.readouterr().err and out.read_text() == "keep"
    assert main(["shape", "pei2015-dv-I", "-o", str(out), "--force"]) == 0
    text = capsys.readouterr().out
    assert "target" in text and "achieved" in text and "d_max" in text
    back = trimesh.load(out, force="mesh", process=False)  # OBJ keeps full precision
    assert back.volume == pytest.approx(PRESETS["pei2015-dv-I"].volume, rel=1e-12, abs=0)
    assert main(["shape", "pei2015-dv-I", "-o", str(tmp_path / "p.xyz")]) != 0
    assert "unknown mesh format" in capsys.readouterr().err


def test_cli_custom_and_errors(tmp_path, capsys) -> None:
    out = tmp_path / "c.ply"
    args = ["shape", "--dmax", "4.2e-4", "--volume", "2e-11", "--area", "3.9e-7", "-o", str(out)]
    assert main([*args, "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["name"] == "custom" and abs(rec["rel_error"]["d_max"]) < EXACT
    back = trimesh.load(out, force="mesh", process=False)
    assert back.volume == pytest.approx(2e-11, rel=1e-6, abs=0)
    # a preset with one override
    out2 = tmp_path / "o.stl"
    assert main(["shape", "pei2015-dv-II", "--dmax", "3.8e-4", "-o", str(out2), "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["target"]["d_max"] == 3.8e-4 and rec["target"]["volume"] == 1.84e-11
    assert abs(rec["rel_error"]["d_max"]) < EXACT
    # errors: one line on stderr, non-zero exit, no file
    bad = tmp_path / "bad.stl"
    assert main(["shape", "--dmax", "4e-4", "--volume", "1.84e-11", "-o", str(bad)]) != 0
    assert "--area" in capsys.readouterr().err
    assert main(["shape", "nope", "-o", str(bad)]) != 0
    assert "unknown preset" in capsys.readouterr().err
    assert main(["shape", "pei2015-dv-I"]) != 0
    assert "-o OUT is required" in capsys.readouterr().err
    assert not bad.exists()
    assert main(["shape", "--list"]) == 0
    listing = capsys.readouterr().out
    assert all(name in listing for name in PRESETS)
