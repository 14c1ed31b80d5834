"""The ``[drum] end_caps`` key (docs/model.md#corners-of-a-mesh): default auto, which is
separate under the fresh-area law and merged under the collision law; choices; errors name
the file, the table, the key and the choices."""

from __future__ import annotations

import tomllib

import pytest

from tribodem.case import case_to_toml, load_case
from tribodem.errors import CaseError


@pytest.mark.parametrize(
    ("law", "caps", "separate"),
    [
        ("collision", None, False),
        ("fresh_area", None, True),
        ("collision", "auto", False),
        ("fresh_area", "auto", True),
        ("collision", "separate", True),
        ("fresh_area", "separate", True),
        ("collision", "merged", False),
        ("fresh_area", "merged", False),
    ],
)
def test_auto_follows_the_law(write_case, law, caps, separate):
    drum = "" if caps is None else f'\n[drum]\nend_caps = "{caps}"\n'
    case = load_case(write_case(extra=f'\n[charge]\nlaw = "{law}"\n{drum}'))
    assert case.drum.end_caps == (caps or "auto")
    assert case.separate_caps is separate
    assert tomllib.loads(case_to_toml(case))["drum"]["end_caps"] == (caps or "auto")


def test_unknown_value_is_refused_naming_the_file_key_and_choices(write_case):
    path = write_case(extra='\n[drum]\nend_caps = "split"\n')
    with pytest.raises(CaseError) as info:
        load_case(path)
    text = str(info.value)
    print(text)
    lines = [ln for ln in text.splitlines() if "end_caps" in ln]
    assert len(lines) == 1
    assert "[drum]" in lines[0] and str(path) in lines[0]
    for choice in ("'auto'", "'separate'", "'merged'"):
        assert choice in lines[0]


def test_a_wrong_type_is_refused_naming_the_file_and_key(write_case):
    path = write_case(extra="\n[drum]\nend_caps = 2\n")
    with pytest.raises(CaseError, match=r"\[drum\].*end_caps") as info:
        load_case(path)
    assert str(path) in str(info.value)
