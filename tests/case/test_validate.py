"""One test per validation error of a case file: each names file, table.key, value, fix."""

from __future__ import annotations

import pytest

from tribodem.case import SCHEMA, load_case
from tribodem.case.schema import REQUIRED
from tribodem.errors import CaseError


def _error(path) -> str:
    with pytest.raises(CaseError) as info:
        load_case(path)
    return str(info.value)


def test_minimal_case_gets_every_default(write_case):
    case = load_case(write_case())
    assert case.name == "t" and case.particles[0].count == 20
    for key, field in SCHEMA["drum"].items():
        assert getattr(case.drum, key) == field.default
    for key, field in SCHEMA["charge"].items():
        assert getattr(case.charge, key) == field.default
    kind = case.particles[0]
    for key, field in SCHEMA["particles"].items():
        if field.default is not REQUIRED and key not in ("name", "spheres"):
            assert getattr(kind, key) == field.default
    assert kind.name == "p1"
    assert case.run.timestep_rayleigh == 0.15 and case.run.timestep_seconds is None


def test_unknown_key_names_the_nearest(write_case):
    path = write_case(extra="\n[drum]\nrpmm = 20\n")
    msg = _error(path)
    assert str(path) in msg and "[drum]" in msg and "'rpmm'" in msg
    assert "did you mean 'rpm'?" in msg


def test_unknown_table_names_the_nearest(write_case):
    msg = _error(write_case(extra="\n[charges]\nk_s = 0.1\n"))
    assert "[charges]" in msg and "did you mean 'charge'?" in msg


def test_wrong_type_string_for_number(write_case):
    msg = _error(write_case(extra='\n[drum]\ndiameter = "3e-3"\n'))
    assert 'diameter = "3e-3"' in msg and "remove the quotes" in msg


def test_wrong_type_fraction_for_integer(write_case):
    msg = _error(write_case(write_case().read_text().replace("count = 20", "count = 20.0")))
    assert "count = 20.0" in msg and "must be an integer; write 20" in msg


def test_wrong_type_bool(write_case):
    msg = _error(write_case(extra="force_timestep = 1\n"))
    assert "force_timestep = 1" in msg and "true or false" in msg


def test_out_of_range(write_case):
    msg = _error(write_case(particles="restitution = 1.3"))
    assert "restitution = 1.3" in msg and "out of range" in msg and "≤ 1" in msg


@pytest.mark.parametrize(
    ("table", "key", "value", "hint"),
    [
        ("drum", "diameter", 3, "in metres it is 0.003"),
        ("particles", "youngs_modulus", 8.7, "in Pa it is 8.7e+09"),
        ("particles", "density", 1.5, "in kg/m³ it is 1500"),
    ],
)
def test_implausible_units(write_case, table, key, value, hint):
    if table == "particles":
        path = write_case(particles=f"{key} = {value}")
    else:
        path = write_case(extra=f"\n[{table}]\n{key} = {value}\n")
    msg = _error(path)
    assert f"{key} = {value}" in msg and "implausible" in msg and hint in msg


def test_missing_required_key(write_case):
    text = write_case().read_text().replace("count = 20\n", "")
    msg = _error(write_case(text))
    assert "missing required key 'count'" in msg and "[particles]" in msg


def test_timestep_seconds_that_look_like_a_fraction(write_case):
    msg = _error(write_case(extra="timestep = 0.15\n"))
    assert "timestep = 0.15" in msg and "'0.15 rayleigh'" in msg


def test_timestep_fraction_above_one(write_case):
    msg = _error(write_case(extra='timestep = "1.5 rayleigh"\n'))
    assert "must be ≤ 1" in msg


def test_bad_choice_names_the_nearest(write_case):
    msg = _error(write_case(particles='sphere_fit = "volum"'))
    assert 'sphere_fit = "volum"' in msg and "did you mean 'volume'?" in msg


def test_missing_mesh_file(write_case):
    text = write_case().read_text().replace("ellipsoid.stl", "nothere.stl")
    msg = _error(write_case(text))
    assert "nothere.stl" in msg and "does not exist" in msg


def test_unknown_preset_names_the_nearest(write_case):
    text = write_case().read_text().replace('"ellipsoid.stl"', '"pei2015-dmax-V"')
    msg = _error(write_case(text))
    assert "not a preset" in msg and "did you mean 'pei2015-dmax-" in msg


def test_kind_names_must_differ_and_be_file_safe(write_case, particle_stl):
    kind = f'[[particles]]\nname = "a"\nshape = "{particle_stl.name}"\ncount = 5\n'
    text = '[case]\nname = "t"\n' + kind + kind + kind.replace('"a"', '"b c"')
    msg = _error(write_case(text))
    assert "name = 'a' is used by more than one kind" in msg
    assert "name = 'b c'" in msg and "letters, digits" in msg


def test_all_problems_reported_together(write_case):
    msg = _error(write_case(extra="\n[drum]\nrpmm = 1\ndiameter = 3\n"))
    assert msg.startswith("2 problems") and msg.count("\n") == 2


def test_settle_times_must_be_ordered(write_case):
    msg = _error(write_case(extra="settle_min_time = 3.0\nsettle_max_time = 2.0\n"))
    assert "settle_min_time = 3.0 s must be below settle_max_time" in msg


def test_invalid_toml_and_missing_file(tmp_path, write_case):
    msg = _error(write_case("[case\nname = 1\n"))
    assert "not valid TOML" in msg
    with pytest.raises(CaseError, match="no such case file"):
        load_case(tmp_path / "missing.toml")


def test_missing_tables(write_case):
    msg = _error(write_case("[drum]\nrpm = 10.0\n"))
    assert "[case]: missing table" in msg and "[particles]: missing table" in msg
