"""The paper's default values live in the case schema only; other modules import them."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import numpy as np
import pytest

import tribodem
import tribodem.constants
from tribodem.analysis.synthetic import write_synthetic_run
from tribodem.case.schema import SCHEMA
from tribodem.impact.plan import ImpactParameters
from tribodem.refdem.scene import ChargeModel

SRC = Path(tribodem.__file__).parent
PAPER_VALUES = {4.52, 4.70, 130e-9, 260e-9, 8.7e9, 2.1e11, 7900.0}
"""Values of the paper's Table 3 that mean nothing else in the package."""
PENDING: set[str] = set()
"""Copies in modules of other owners, still to be replaced by a schema import."""


def _default(table: str, key: str):
    return SCHEMA[table][key].default


def test_impact_parameters_take_the_schema_defaults():
    p = ImpactParameters()
    assert (p.youngs_particle, p.poisson_particle, p.density, p.work_function_particle) == (
        _default("particles", "youngs_modulus"),
        _default("particles", "poisson_ratio"),
        _default("particles", "density"),
        _default("particles", "work_function"),
    )
    assert (p.youngs_wall, p.poisson_wall, p.friction, p.work_function_wall) == (
        _default("drum", "youngs_modulus"),
        _default("drum", "poisson_ratio"),
        _default("drum", "friction"),
        _default("drum", "work_function"),
    )
    charge = ("k_s", "gap_wall", "gap_particle", "image_factor")
    assert [getattr(p, k) for k in charge] == [_default("charge", k) for k in charge]


def test_reference_charge_model_and_constants_take_the_schema_defaults():
    m = ChargeModel(k_s=1.0)
    for key in ("gap_wall", "gap_particle", "image_factor"):
        assert getattr(m, key) == _default("charge", key)
    # constants, the lowest module, imports no case module (tests/test_import_graph.py):
    # the alias it had of the schema's density is gone, and says where the value lives
    with pytest.raises(AttributeError, match=r'SCHEMA\["particles"\]\["density"\]'):
        _ = tribodem.constants.DEFAULT_DENSITY


def test_synthetic_run_records_the_schema_defaults(tmp_path):
    write_synthetic_run(tmp_path, np.random.default_rng(1), n_frames=3, n_particles=2)
    info = json.loads((tmp_path / "run.json").read_text())
    assert info["drum"]["diameter"] == _default("drum", "diameter")
    for key in ("length", "triangles", "rpm", "work_function"):
        assert info["drum"][key] == _default("drum", key)
    for key in ("k_s", "gap_wall", "gap_particle", "image_factor"):
        assert info["charge"][key] == _default("charge", key)
    ptype = info["particle_types"]["1"]
    assert ptype["work_function"] == _default("particles", "work_function")
    assert ptype["mass"] == 1.84e-11 * _default("particles", "density")


def _numbers(path: Path) -> list[tuple[int, float]]:
    return [
        (n.lineno, n.value)
        for n in ast.walk(ast.parse(path.read_text()))
        if isinstance(n, ast.Constant) and type(n.value) in (int, float)
    ]


def test_no_other_module_copies_a_paper_value():
    found = []
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).as_posix()
        if rel == "case/schema.py" or rel in PENDING:
            continue
        found += [f"{rel}:{line}: {v!r}" for line, v in _numbers(path) if v in PAPER_VALUES]
    assert found == []


def test_the_scanned_values_are_schema_defaults():
    defaults = {
        f.default
        for table in SCHEMA.values()
        for f in table.values()
        if isinstance(f.default, float)
    }
    assert PAPER_VALUES <= defaults
