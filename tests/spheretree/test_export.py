"""LIGGGHTS template and JSON output: exact round trip, conventions, CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
from tests.spheretree.conftest import FAST

from tribodem.cli import main
from tribodem.errors import SphereTreeError
from tribodem.mesh.mass import mass_properties
from tribodem.spheretree import build_sphere_tree, inertia6, write_json, write_liggghts_template


@pytest.fixture(scope="module")
def tree(ellipsoid):
    return build_sphere_tree(ellipsoid, 3, **FAST)


def test_template_round_trips_in_full_precision(tree, tmp_path):
    info = write_liggghts_template(tree, tmp_path / "p.spheres", density=1500.0)
    rows = [
        line
        for line in (tmp_path / "p.spheres").read_text().splitlines()
        if line and not line.startswith("#")
    ]
    assert len(rows) == info.nspheres == 3  # LIGGGHTS requires count == nspheres
    back = np.array([[float(v) for v in row.split()] for row in rows])
    assert np.array_equal(back, tree.spheres)  # bit-exact


def test_template_mass_inertia_and_area(tree, ellipsoid, tmp_path):
    rho = 1500.0
    info = write_liggghts_template(tree, tmp_path / "p.spheres", density=rho)
    mp = mass_properties(ellipsoid.vertices, ellipsoid.faces, density=rho)
    assert info.mass == pytest.approx(mp.mass, rel=1e-12, abs=0)
    i = mp.inertia
    assert info.inertia == pytest.approx(
        (i[0, 0], i[0, 1], i[0, 2], i[1, 1], i[1, 2], i[2, 2]), rel=1e-12, abs=0
    )
    assert info.a_sp == pytest.approx(ellipsoid.area / 3, rel=1e-12, abs=0)
    args = info.fix_arguments(template_type=2)
    assert "nspheres 3 " in args and " type 2 " in args and args.endswith("use_density")
    assert repr(info.mass) in args  # full precision
    with pytest.raises(SphereTreeError, match="density"):
        write_liggghts_template(tree, tmp_path / "q", density=-1.0)


def test_inertia6_order():
    t = np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 5.0], [3.0, 5.0, 6.0]])
    assert inertia6(t) == (1.0, 2.0, 3.0, 4.0, 5.0, 6.0)


def test_json_record(tree, tmp_path):
    rec = json.loads(write_json(tree, tmp_path / "t.json").read_text())
    assert np.array_equal(np.array(rec["spheres"]), tree.spheres)
    assert rec["nspheres"] == 3 and rec["a_sp"] == tree.a_sp


def test_cli_spheres_json(ellipsoid, tmp_path, capsys):
    stl = tmp_path / "ell.stl"
    ellipsoid.export(stl)
    out, tpl = tmp_path / "out.json", tmp_path / "ell.spheres"
    code = main(
        [
            "spheres",
            str(stl),
            "-n",
            "2",
            "--seeds",
            "400",
            "--json",
            "-o",
            str(out),
            "--template",
            str(tpl),
        ]
    )
    assert code == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec == json.loads(out.read_text())
    assert len(rec["spheres"]) == 2 and all(len(s) == 4 for s in rec["spheres"])
    for key in ("volume_error", "iou", "coverage", "max_out", "max_in", "inertia_error"):
        assert np.isfinite(rec["metrics"][key])
    assert rec["time_s"] > 0
    assert len([ln for ln in tpl.read_text().splitlines() if not ln.startswith("#")]) == 2


def test_cli_bad_n_is_one_line_error(ellipsoid, tmp_path, capsys):
    stl = tmp_path / "ell.stl"
    ellipsoid.export(stl)
    assert main(["spheres", str(stl), "-n", "0"]) != 0
    err = capsys.readouterr().err
    assert "-n" in err and "1 to 64" in err and len(err.strip().splitlines()) == 1
