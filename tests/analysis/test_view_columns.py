"""``tribodem analyse`` of a two-laws view (benchmarks/two_laws.py): its thermo and dump
columns are a second fix's, ``f_tribo_b[k]``, which Debian's LIGGGHTS prints in the log
header cut to ``tribo_b[``. Every field is read through run.json's column maps."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from tribodem.analysis.synthetic import write_synthetic_run
from tribodem.cli import main
from tribodem.tribo_columns import GLOBAL_INDEX

K_C, SIGMA_INF, OVERSHOOTS = 0.9, 6.13e-6, 186
FIELDS = ("wall_charge", "particle_charge", "overshoots")


def _as_view(run_dir, fix: str = "tribo_b") -> None:
    """Turn a synthetic run into a view of a second fix ``fix``: the log's charging block
    gets the first fix's columns (other values: a tenth, no overshoots) before the second
    fix's (the synthetic values), headed as LIGGGHTS prints them, after the echoed
    thermo_style line; the dumps and run.json name the second fix's columns."""
    cols = [GLOBAL_INDEX[f] for f in FIELDS]
    first = [f"f_tribo[{k}]" for k in cols]
    second = [f"f_{fix}[{k}]" for k in cols]
    lines = (run_dir / "log.liggghts").read_text().splitlines()
    out, inside = [], False
    for ln in lines:
        toks = ln.split()
        if toks and toks[0] == "Step" and "f_tribo[1]" in toks:
            out.append("thermo_style custom step time atoms " + " ".join(first + second))
            cut = [f"{fix}["[:8] if len(f"{fix}[1]") > 8 else n[2:] for n in second]
            out.append("    Step     Time    Atoms " + " ".join([n[2:] for n in first] + cut))
            inside = True
            continue
        if inside and toks and toks[0].isdigit():
            s, t, n, w, q, c = toks
            out.append(f"{s} {t} {n} {float(w) / 10:.9g} {float(q) / 10:.9g} 0 {w} {q} {c}")
            continue
        inside = inside and not ln.startswith("Loop time")
        out.append(ln)
    (run_dir / "log.liggghts").write_text("\n".join(out) + "\n")
    for dump in (run_dir / "post").glob("dump.*.txt"):
        dump.write_text(dump.read_text().replace("f_tribo[", f"f_{fix}["))
    man = json.loads((run_dir / "run.json").read_text())
    for key in ("thermo_columns", "dump_columns"):
        man[key] = {k: v.replace("f_tribo[", f"f_{fix}[") for k, v in man[key].items()}
    man["thermo_columns"]["max_gain"] = f"f_{fix}[{GLOBAL_INDEX['max_gain']}]"  # not logged
    (run_dir / "run.json").write_text(json.dumps(man))


@pytest.mark.parametrize("fix", ["tribo_b", "t2"])
def test_analyse_of_a_view_reads_the_second_fix_columns(tmp_path, fix):
    run = write_synthetic_run(
        tmp_path / "r",
        np.random.default_rng(11),
        n_particles=12,
        nspheres=4,
        n_frames=30,
        t_end=3.0,
        k_c=K_C,
        sigma_inf=SIGMA_INF,
        overshoots=OVERSHOOTS,
    )
    _as_view(run.run_dir, fix)
    assert main(["analyse", str(run.run_dir), "--quiet", "--no-figures"]) == 0
    fit = json.loads((run.run_dir / "analysis/fit.json").read_text())
    assert fit["overshoots"] == OVERSHOOTS and fit["ok"] is False  # the second fix's counter
    assert "max_gain" in fit and fit["max_gain"] is None  # mapped, not in the log
    assert fit["k_c"] == pytest.approx(K_C, rel=1e-4)
    ts = pd.read_csv(run.run_dir / "analysis/timeseries.csv")
    wall = np.interp(run.steps, run.log_steps, run.wall_charge)  # at the dump steps
    assert len(ts) == len(run.steps)
    inside = np.isfinite(ts["wall_charge"])
    assert inside.sum() >= len(ts) - 1  # the log ends at the last dump
    np.testing.assert_allclose(ts["wall_charge"][inside], wall[inside], rtol=1e-6)
