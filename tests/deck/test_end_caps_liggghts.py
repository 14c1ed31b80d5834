"""``cases/quick.toml`` under the fresh-area law in LIGGGHTS (marker liggghts): the deck's
drum is two wall meshes (``[drum] end_caps`` auto: cylinder ``drum``, end caps ``caps``,
docs/model.md#corners-of-a-mesh); a short settle and a few hundred steps of rotation run,
and the wall charge (all meshes, f_tribo[1]) is the sum of the two mesh charges
(f_tribo[9], f_tribo[10]) and minus the particle charge."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from tribodem.case import load_case, resolve_case
from tribodem.deck.rundir import write_run_dir
from tribodem.deck.simulate import simulate
from tribodem.errors import EngineError

pytestmark = pytest.mark.liggghts

CASES = Path(__file__).resolve().parents[2] / "cases"
STEPS = 400  # rotation steps


@pytest.fixture(autouse=True)
def _driver():
    from tribodem.engine import find_driver

    try:
        find_driver()
    except EngineError as exc:
        pytest.skip(f"liggghts-tribo not built: {exc}")


def _rows(log: Path) -> list[dict[str, float]]:
    rows, header = [], None
    for line in log.read_text(errors="replace").splitlines():
        toks = line.split()
        if toks[:1] == ["Step"]:
            header = toks
        elif header and len(toks) == len(header) and toks[0].isdigit():
            rows.append(dict(zip(header, map(float, toks), strict=True)))
        elif toks[:2] == ["Loop", "time"]:
            header = None
    return rows


def test_quick_fresh_area_runs_with_two_wall_meshes(tmp_path):
    res0 = resolve_case(load_case(CASES / "quick.toml", overrides=["charge.law=fresh_area"]))
    dt = res0.timestep
    rot = STEPS * dt
    sets = [
        "charge.law=fresh_area",
        "run.settle_velocity=1.0",  # stop at the first check after settle_min_time
        "run.settle_min_time=0.03",
        "run.settle_max_time=0.05",
        f"run.settle_check_interval={200 * dt!r}",
        f"run.thermo_interval={100 * dt!r}",
        f"run.duration={rot!r}",
        f"run.dump_interval={rot!r}",
        f"run.restart_interval={rot!r}",
    ]
    res = resolve_case(load_case(CASES / "quick.toml", overrides=sets))
    assert res.case.separate_caps
    run = tmp_path / "run"
    write_run_dir(res, run)
    deck = (run / "in.tribodem").read_text()
    assert deck.count("meshes drum caps") == 4  # wall/gran x3, fix tribocharge
    # print the two mesh charges too
    th = re.search(r"^thermo_style custom (.*f_tribo\[6\].*)$", deck, re.M)
    assert th is not None
    (run / "in.tribodem").write_text(
        deck.replace(th.group(0), th.group(0) + " f_tribo[9] f_tribo[10]", 1)
    )
    out = simulate(run, report=None)
    assert json.loads((run / "run.json").read_text())["status"] == "complete"
    assert out.end_step - out.charge_start_step == STEPS
    rows = [r for r in _rows(run / "log.liggghts") if "tribo[9]" in r]
    last = rows[-1]
    # LIGGGHTS cuts the header of the last column to "tribo[10"
    caps = next(v for k, v in last.items() if k.startswith("tribo[10"))
    wall, part, drum = last["tribo[1]"], last["tribo[2]"], last["tribo[9]"]
    print(f"wall {wall:.6e} C (drum {drum:.6e}, caps {caps:.6e}), particles {part:.6e} C")
    assert part > 0.0 and drum < 0.0
    assert wall == pytest.approx(-part, rel=1e-12, abs=0.0)
    assert wall == pytest.approx(drum + caps, rel=1e-12, abs=0.0)
    assert "corners-of-a-mesh" not in (run / "log.stdout").read_text()  # no corner warning
