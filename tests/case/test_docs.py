"""cases/README.md documents every key of the schema, and every shipped case validates."""

from __future__ import annotations

from pathlib import Path

import pytest

from tribodem.case import SCHEMA, load_case

CASES = Path(__file__).resolve().parents[2] / "cases"


def test_every_key_is_documented():
    text = (CASES / "README.md").read_text()
    for table, fields in SCHEMA.items():
        section = text.split(f"### `[{table}]`" if table != "particles" else "### `[[particles]]`")
        assert len(section) == 2, table
        body = section[1].split("\n### ")[0]
        for key in fields:
            assert f"| `{key}` |" in body, f"[{table}] {key}"


@pytest.mark.parametrize("path", sorted(CASES.glob("*.toml")), ids=lambda p: p.stem)
def test_shipped_cases_validate(path):
    case = load_case(path)
    assert case.name == path.stem
    assert "RUNTIME" not in path.read_text()  # the expected run time is filled in


def test_case_name_must_be_file_safe(write_case):
    from tribodem.errors import CaseError

    text = write_case().read_text().replace('name = "t"', 'name = "my run"')
    with pytest.raises(CaseError, match="name = 'my run': use letters"):
        load_case(write_case(text))
