"""Safe run output: a run is swapped in only when complete, ``--force`` removes only the files
the run wrote (``run.json["written"]``), and a folder that is not a run is never replaced."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from tests.deck.conftest import case_text

from tribodem.cli import main
from tribodem.deck import rundir
from tribodem.deck.runfiles import ANALYSIS_FILES, GENERATED, LOG_NAME, owned_files

LOG = LOG_NAME

# what simulate and analyse write into a run (names of the deck template and the pipeline)
SIMULATED = {
    "log.liggghts": "log",
    "log.stdout": "stdout",
    "charge_start.txt": "100\n",
    "done.txt": "200\n",
    "post/dump.100.txt": "frame 100",
    "post/dump.200.txt": "frame 200",
    "restart/settled.restart": "r",
    "restart/tribodem.200.restart": "r",
    "analysis/timeseries.csv": "time\n",
    "analysis/fit.json": "{}",
    "analysis/charging.png": "png",
}
# what a user puts beside them
USER = {
    "analysis/notes.txt": "my notes",
    "analysis/chapter3.tex": "\\chapter{Results}",
    "post/my_plot.png": "mine",
    "restart/keep.restart": "mine",
    "README.md": "what this run is",
    "extra/data.csv": "1,2",
}


@pytest.fixture
def case(particle_stl, tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(case_text(particle_stl))
    return path


def _deck(case, run, *flags) -> int:
    return main(["deck", str(case), "-o", str(run), "--quiet", *flags])


def _write(root: Path, files: dict[str, str]) -> None:
    for rel, text in files.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)


def _tree(root: Path) -> dict[str, bytes]:
    """Every file under ``root`` (relative path → content)."""
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in root.rglob("*") if p.is_file()}


def _one_line_error(err: str) -> str:
    """The one error line of stderr (progress lines before it are allowed)."""
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert "Traceback" not in err and lines and "error:" in lines[-1], err
    assert not [ln for ln in lines[:-1] if "error" in ln], err
    return lines[-1]


def test_manifest_lists_every_rendered_file(case, tmp_path):
    run = tmp_path / "run"
    assert _deck(case, run) == 0
    written = json.loads((run / "run.json").read_text())["written"]
    assert written["files"] == sorted(_tree(run))
    assert written["patterns"] == list(GENERATED)
    assert not [p for p in os.listdir(tmp_path) if ".tmp-" in p]  # the sibling was renamed
    assert oct(run.stat().st_mode & 0o777) == oct(0o777 & ~_umask())  # not mkdtemp's 0700


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_force_removes_only_what_the_run_wrote(case, tmp_path, capsys):
    run = tmp_path / "run"
    assert _deck(case, run) == 0
    rendered = _tree(run)
    _write(run, SIMULATED | USER)
    assert sorted(owned_files(run, json.loads((run / "run.json").read_text()))) == sorted(
        [*rendered, *SIMULATED]
    )
    assert _deck(case, run) != 0  # without --force: refused, nothing touched
    assert "already holds a run" in _one_line_error(capsys.readouterr().err)
    assert _tree(run) == rendered | {k: v.encode() for k, v in (SIMULATED | USER).items()}

    assert _deck(case, run, "--force") == 0
    after = _tree(run)
    assert set(after) == set(rendered) | set(USER)
    for rel, text in USER.items():
        assert after[rel] == text.encode(), rel
    assert json.loads(after["run.json"])["status"] == "rendered"
    assert not [p for p in os.listdir(run) if p.startswith(".tribodem-")]


def test_force_prunes_owned_folders_left_empty(case, tmp_path):
    run = tmp_path / "run"
    assert _deck(case, run) == 0
    _write(run, SIMULATED)
    assert _deck(case, run, "--force") == 0
    assert not (run / "analysis").exists()  # only the analysis wrote into it
    assert (run / "post").is_dir() and not os.listdir(run / "post")  # rendered empty again


@pytest.mark.parametrize(
    "content",
    [
        None,  # no run.json: the folder only has a user's chapter
        "not json {",
        json.dumps({"case_name": "x"}),  # JSON, but not written by tribodem
        json.dumps([1, 2]),
    ],
)
def test_a_folder_that_is_not_a_run_is_never_replaced(case, tmp_path, capsys, content):
    run = tmp_path / "thesis"
    _write(run, {"analysis/chapter3.tex": "\\chapter{Results}"})
    if content is not None:
        (run / "run.json").write_text(content)
    before = _tree(run)
    for flags in ((), ("--force",)):
        assert _deck(case, run, *flags) != 0
        line = _one_line_error(capsys.readouterr().err)
        assert str(run) in line and "another directory" in line
        assert "already holds a run" not in line
    assert _tree(run) == before


def test_a_manifest_path_outside_the_run_is_refused(case, tmp_path, capsys):
    run = tmp_path / "run"
    assert _deck(case, run) == 0
    outside = tmp_path / "precious.txt"
    outside.write_text("keep")
    info = json.loads((run / "run.json").read_text())
    info["written"]["files"].append("../precious.txt")
    (run / "run.json").write_text(json.dumps(info))
    assert _deck(case, run, "--force") != 0
    assert "../precious.txt" in _one_line_error(capsys.readouterr().err)
    assert outside.read_text() == "keep"


def test_an_empty_folder_is_rendered_into(case, tmp_path):
    run = tmp_path / "empty"
    run.mkdir()
    (run / ".tribodem-render-killed").mkdir()  # left by a render that was killed
    assert _deck(case, run) == 0
    assert (run / "in.tribodem").is_file() and not (run / ".tribodem-render-killed").exists()


def test_a_run_json_without_manifest_gets_this_versions_rule(case, tmp_path):
    """A run rendered before run.json had "written": the rendered names are known."""
    run = tmp_path / "run"
    assert _deck(case, run) == 0
    info = json.loads((run / "run.json").read_text())
    del info["written"]
    (run / "run.json").write_text(json.dumps(info))
    _write(run, SIMULATED | USER)
    assert _deck(case, run, "--force") == 0
    assert set(_tree(run)) == set(
        json.loads((run / "run.json").read_text())["written"]["files"]
    ) | set(USER)


def test_a_user_file_where_the_new_run_writes_is_refused(case, tmp_path, capsys):
    run = tmp_path / "run"
    assert _deck(case, run) == 0
    info = json.loads((run / "run.json").read_text())
    info["written"]["files"].remove("job.slurm")  # as if the user had written it
    (run / "run.json").write_text(json.dumps(info))
    before = _tree(run)
    assert _deck(case, run, "--force") != 0
    line = _one_line_error(capsys.readouterr().err)
    assert "job.slurm" in line and "nothing was changed" in line
    assert _tree(run) == before
    assert not [p for p in os.listdir(run) if p.startswith(".tribodem-")]


class _Boom(RuntimeError):
    pass


def _fail_midway(*args, **kwargs):
    raise _Boom("template missing")  # after particles/, drum.stl and case.toml were written


def test_a_failed_render_leaves_the_old_run_intact(case, tmp_path, monkeypatch):
    run = tmp_path / "run"
    assert _deck(case, run) == 0
    _write(run, SIMULATED | USER)
    before = _tree(run)
    monkeypatch.setattr(rundir, "render_deck", _fail_midway)
    with pytest.raises(_Boom):
        _deck(case, run, "--force")
    assert _tree(run) == before
    assert not [p for p in os.listdir(run) if p.startswith(".tribodem-")]


def test_a_failed_render_of_a_new_run_leaves_nothing(case, tmp_path, monkeypatch):
    monkeypatch.setattr(rundir, "render_deck", _fail_midway)
    with pytest.raises(_Boom):
        _deck(case, tmp_path / "new" / "deeper" / "run")
    assert not (tmp_path / "new").exists()  # the folders it created are removed too
    assert not [p for p in os.listdir(tmp_path) if ".tmp-" in p]


def test_an_interrupted_render_leaves_the_old_run_intact(case, tmp_path, monkeypatch):
    run = tmp_path / "run"
    assert _deck(case, run) == 0
    before = _tree(run)

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(rundir, "slurm_script", interrupt)  # the last file before run.json
    assert _deck(case, run, "--force") == 130
    assert _tree(run) == before


def test_the_generated_patterns_cover_the_analysis(tmp_path, rng):
    """Every file ``tribodem analyse`` writes is named by the manifest rule."""
    from tribodem.analysis.pipeline import analyse_run
    from tribodem.analysis.synthetic import write_synthetic_run

    run = tmp_path / "syn"
    write_synthetic_run(run, rng, n_particles=6, nspheres=2, n_frames=6)
    analyse_run(run)
    written = {p.relative_to(run).as_posix() for p in (run / "analysis").iterdir()}
    assert written <= {f"analysis/{n}" for n in ANALYSIS_FILES}
    info = {"tribodem_version": "x", "written": {"files": [], "patterns": list(GENERATED)}}
    assert written <= set(owned_files(run, info))


def test_run_with_the_reference_engine_follows_the_same_rules(case, tmp_path, monkeypatch, capsys):
    """``tribodem run --engine reference`` renders through the same writer: a non-run folder is
    refused, ``--force`` keeps the user's files and removes what the engine wrote."""
    import tribodem.engine.reference as refrun

    calls = []

    def engine(run_dir, report=None, **kwargs):  # writes what the reference engine writes
        calls.append(Path(run_dir))
        n = len(calls)
        _write(Path(run_dir), {LOG: f"call {n}", f"post/dump.{n}00.txt": "frame", "done.txt": ""})
        raise KeyboardInterrupt  # stop before the analysis

    monkeypatch.setattr(refrun, "simulate_reference", engine)
    thesis = tmp_path / "thesis"
    _write(thesis, {"analysis/chapter3.tex": "text"})
    argv = ["run", str(case), "--engine", "reference", "--quiet", "--force", "-o"]
    assert main([*argv, str(thesis)]) != 0
    assert "not a tribodem run" in _one_line_error(capsys.readouterr().err)
    assert _tree(thesis) == {"analysis/chapter3.tex": b"text"} and not calls

    run = tmp_path / "run"
    assert main([*argv, str(run)]) == 130 and calls == [run]
    rendered = set(json.loads((run / "run.json").read_text())["written"]["files"])
    _write(run, USER)
    assert main([*argv, str(run)]) == 130 and calls == [run, run]
    assert set(_tree(run)) == rendered | set(USER) | {LOG, "post/dump.200.txt", "done.txt"}
    assert (run / LOG).read_text() == "call 2"
    assert (run / "analysis/notes.txt").read_text() == USER["analysis/notes.txt"]
