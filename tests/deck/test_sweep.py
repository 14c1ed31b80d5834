"""``tribodem sweep``: a cross product of run directories, its manifest, its SLURM job array,
``--local`` runs of the points (LIGGGHTS) and the gathered CSV."""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
import tomllib

import pandas as pd
import pytest
from tests.deck.conftest import case_text

from tribodem.cli import main
from tribodem.errors import CaseError, OverrideError
from tribodem.sweep import SWEEP_JSON, SWEEP_SLURM, gather, parse_vary, plan_points

FAST_RUN = """settle_velocity = 1e-2
settle_max_time = 0.05
duration = 0.004
dump_interval = 0.001
restart_interval = 0.002
"""


@pytest.fixture
def case_file(particle_stl, tmp_path):
    path = tmp_path / "c.toml"
    text = case_text(particle_stl, (("a", 12, 1),)).replace(
        "duration = 0.01\ndump_interval = 0.005\nrestart_interval = 0.005\n", FAST_RUN
    )
    path.write_text(text)
    return path


def _render(case_file, out, *extra):
    return main(
        [
            "sweep",
            str(case_file),
            "--vary",
            "run.stiffness_scale=1e-3,2e-3",
            "--beds",
            "2",
            "-o",
            str(out),
            "--quiet",
            *extra,
        ]
    )


def test_parse_vary_splits_the_values_and_refuses_bad_ones():
    v = parse_vary("run.stiffness_scale = 1e-4, 3e-4")
    assert v.key == "run.stiffness_scale" and v.values == ("1e-4", "3e-4")
    for bad in ("run.stiffness_scale", "run.stiffness_scale=1e-4,", "=1", "drum.rpm=10,10"):
        with pytest.raises(OverrideError, match="--vary"):
            parse_vary(bad)


def test_points_are_the_cross_product_times_the_beds():
    pts = plan_points([parse_vary("drum.rpm=10,20,30"), parse_vary("charge.k_s=0.01,0.02")], 2, 5)
    assert len(pts) == 3 * 2 * 2
    combos = {(p["values"]["drum.rpm"], p["values"]["charge.k_s"], p["seed"]) for p in pts}
    assert len(combos) == 12  # all distinct
    assert [p["index"] for p in pts] == list(range(12))
    assert {p["seed"] for p in pts} == {5, 6} and {p["bed"] for p in pts} == {0, 1}
    assert pts[0]["overrides"] == ["drum.rpm=10", "charge.k_s=0.01", "case.seed=5"]
    assert pts[-1]["overrides"] == ["drum.rpm=30", "charge.k_s=0.02", "case.seed=6"]
    assert len({p["dir"] for p in pts}) == 12
    one_bed = plan_points([parse_vary("drum.rpm=10,20")], 1, 5)
    assert [p["overrides"] for p in one_bed] == [["drum.rpm=10"], ["drum.rpm=20"]]


def test_render_writes_four_distinct_runs_a_manifest_and_a_job_array(case_file, tmp_path):
    out = tmp_path / "sw"
    assert _render(case_file, out) == 0
    manifest = json.loads((out / SWEEP_JSON).read_text())
    pts = manifest["points"]
    assert len(pts) == 4 and manifest["beds"] == 2
    assert manifest["vary"] == {"run.stiffness_scale": ["1e-3", "2e-3"]}
    seen = set()
    for p in pts:
        run = out / p["dir"]
        resolved = tomllib.loads((run / "case.toml").read_text())
        info = json.loads((run / "run.json").read_text())
        scale = float(p["values"]["run.stiffness_scale"])
        assert resolved["run"]["stiffness_scale"] == scale == info["stiffness_scale"]
        assert resolved["case"]["seed"] == 3 + p["bed"] == p["seed"]  # case_text's seed is 3
        assert info["overrides"] == p["overrides"] and p["status"] == "rendered"
        seen.add((scale, p["seed"]))
    assert seen == {(1e-3, 3), (1e-3, 4), (2e-3, 3), (2e-3, 4)}
    # the stiffness scale sets the timestep: dt ∝ t_R ∝ 1/√E
    dts = {
        p["values"]["run.stiffness_scale"]: json.loads((out / p["dir"] / "run.json").read_text())[
            "timestep"
        ]
        for p in pts
    }
    assert dts["1e-3"] / dts["2e-3"] == pytest.approx(2**0.5, rel=1e-9, abs=0)

    script = (out / SWEEP_SLURM).read_text()
    assert subprocess.run(["bash", "-n", str(out / SWEEP_SLURM)]).returncode == 0
    assert "#SBATCH --array=0-3\n" in script and "#SBATCH --requeue" in script
    listed = re.search(r"^POINTS=\((.*)\)$", script, re.M).group(1).split()
    assert listed == [p["dir"] for p in pts]  # task i runs point i
    assert 'simulate "$RUN" --resume' in script and 'analyse "$RUN" --no-figures' in script
    limit = 2 * max(p["estimate_seconds"] for p in pts) + 1800  # twice the longest + 30 min
    h, m, _ = re.search(r"--time=(\d+):(\d+):(\d+)", script).groups()
    assert int(h) * 60 + int(m) == math.ceil(limit / 60)


def test_render_refuses_a_folder_in_use_and_a_point_the_deck_refuses(case_file, tmp_path, capsys):
    out = tmp_path / "sw"
    assert _render(case_file, out) == 0
    assert _render(case_file, out) == 2  # a second render into the same folder
    err = capsys.readouterr().err
    assert "already holds a sweep" in err and "Traceback" not in err
    bad = tmp_path / "bad"
    rc = main(
        [
            "sweep",
            str(case_file),
            "--vary",
            "run.timestep=0.1 rayleigh,0.5 rayleigh",
            "-o",
            str(bad),
        ]
    )
    err = capsys.readouterr().err
    assert rc == 1 and "sweep point p001" in err and "above the stable limit" in err
    assert not bad.exists()  # nothing is written when a point is refused
    rc = main(["sweep", str(case_file), "--vary", "run.no_such_key=1,2", "-o", str(bad)])
    err = capsys.readouterr().err
    assert rc == 2 and "unknown key 'no_such_key'" in err and not bad.exists()


def test_gather_of_a_rendered_sweep_lists_every_point_not_analysed(case_file, tmp_path):
    out = tmp_path / "sw"
    assert _render(case_file, out) == 0
    table = gather(out)
    assert list(table.columns[:5]) == ["point", "bed", "seed", "run.stiffness_scale", "status"]
    assert (table["status"] == "rendered").all() and not table["ok"].any()
    assert sorted(table["run.stiffness_scale"]) == [1e-3, 1e-3, 2e-3, 2e-3]
    assert table["k_c"].isna().all()


@pytest.mark.liggghts
def test_local_runs_two_at_a_time_skips_finished_points_and_gathers(case_file, tmp_path, capsys):
    from tribodem.engine import find_driver
    from tribodem.errors import EngineError

    try:
        find_driver()
    except EngineError as exc:
        pytest.skip(f"liggghts-tribo not built: {exc}")
    if shutil.which("mpirun") is None:
        pytest.skip("mpirun not installed")
    out = tmp_path / "sw"
    assert _render(case_file, out) == 0
    capsys.readouterr()
    assert main(["sweep", str(out), "--local", "-j", "2"]) == 0
    text = capsys.readouterr().out
    assert text.count(": analysed (") == 4 and "points: 4 analysed" in text
    table = pd.read_csv(out / "sweep.csv")
    assert len(table) == 4 and (table["status"] == "analysed").all()
    assert table["k_c"].notna().all() and (table["sigma_inf"] > 0).all()
    for p in json.loads((out / SWEEP_JSON).read_text())["points"]:
        assert p["status"] == "analysed"
        assert (out / p["dir"] / "done.txt").is_file()
    # the two beds of a point are different beds: their charge histories differ
    by_seed = table.groupby("run.stiffness_scale")["sigma_inf"].nunique()
    assert (by_seed == 2).all()
    assert main(["sweep", str(out), "--local", "-j", "2"]) == 0  # everything done: skipped
    assert capsys.readouterr().out.count("already analysed, skipped") == 4
    compared = tmp_path / "compare.csv"
    assert main(["compare", str(out), "-o", str(tmp_path / "c.png"), "--csv", str(compared)]) == 0
    rows = pd.read_csv(compared)  # tribodem compare DIR: the same points, the same k_c
    assert list(rows["k_c"]) == pytest.approx(list(table["k_c"]), rel=1e-12, abs=0)


@pytest.mark.liggghts
def test_a_failed_point_is_recorded_and_the_others_go_on(case_file, tmp_path, capsys):
    from tribodem.engine import find_driver
    from tribodem.errors import EngineError

    try:
        find_driver()
    except EngineError as exc:
        pytest.skip(f"liggghts-tribo not built: {exc}")
    out = tmp_path / "sw"
    assert (
        main(["sweep", str(case_file), "--vary", "drum.rpm=30,40", "-o", str(out), "--quiet"]) == 0
    )
    pts = json.loads((out / SWEEP_JSON).read_text())["points"]
    broken = out / pts[0]["dir"] / "in.tribodem"
    broken.write_text(
        broken.read_text().replace("\natom_style", "\nno_such_command\natom_style", 1)
    )
    capsys.readouterr()
    assert main(["sweep", str(out), "--local"]) == 1
    text = capsys.readouterr().out
    assert f"{pts[0]['dir']}: failed" in text and f"{pts[1]['dir']}: analysed" in text
    recorded = json.loads((out / SWEEP_JSON).read_text())["points"]
    assert recorded[0]["status"] == "failed" and "simulate exited" in recorded[0]["error"]
    assert recorded[1]["status"] == "analysed"
    table = pd.read_csv(out / "sweep.csv")
    assert list(table["status"]) == ["failed", "analysed"]


@pytest.mark.liggghts
def test_a_requeued_task_resumes_its_point_from_the_newest_restart(case_file, tmp_path):
    """Task 0 of sweep.slurm (run by bash, as sbatch would) stopped by SIGTERM after its first
    periodic restart, like a SLURM time-out or pre-emption, then run again."""
    import os
    import signal
    import time

    from tribodem.engine import find_driver
    from tribodem.errors import EngineError

    try:
        find_driver()
    except EngineError as exc:
        pytest.skip(f"liggghts-tribo not built: {exc}")
    out = tmp_path / "sw"
    sets = ["--set", "run.duration=0.06", "--set", "run.restart_interval=0.01"]
    assert main(["sweep", str(case_file), "--beds", "2", "-o", str(out), "--quiet", *sets]) == 0
    run = out / json.loads((out / SWEEP_JSON).read_text())["points"][0]["dir"]
    env = {**os.environ, "SLURM_ARRAY_TASK_ID": "0"}
    task = ["bash", str(out / SWEEP_SLURM)]
    proc = subprocess.Popen(
        task,
        env=env,
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 60
    while not list((run / "restart").glob("tribodem.*.restart")) and proc.poll() is None:
        assert time.monotonic() < deadline
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode != 0 and "interrupted by SIGTERM" in err
    assert json.loads((run / "run.json").read_text())["status"] == "interrupted"
    again = subprocess.run(task, env=env, capture_output=True, text=True, timeout=120)
    assert again.returncode == 0, again.stderr
    assert "(resumed from tribodem." in again.stdout
    assert (run / "done.txt").is_file() and (run / "analysis" / "fit.json").is_file()


def test_compare_of_a_sweep_folder_is_its_simulated_points(case_file, tmp_path, capsys):
    from tribodem.sweep import expand_sweeps

    out = tmp_path / "sw"
    assert _render(case_file, out) == 0
    pts = json.loads((out / SWEEP_JSON).read_text())["points"]
    with pytest.raises(CaseError, match="no point of this sweep is simulated yet"):
        expand_sweeps([out])
    for p in pts[1::2]:  # pretend points 1 and 3 finished
        (out / p["dir"] / "done.txt").write_text("1\n")
    other = tmp_path / "some-run"
    assert expand_sweeps([other, out]) == [other, out / pts[1]["dir"], out / pts[3]["dir"]]
    assert main(["compare", str(out), "-o", str(tmp_path / "c.png")]) == 1  # no dumps to read
    assert "Traceback" not in capsys.readouterr().err
