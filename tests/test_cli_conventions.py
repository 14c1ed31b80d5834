"""CLI conventions (issue 17 item 7): ``--seed`` everywhere (``--rng`` a deprecated alias),
progress on stderr, ``--json`` of deck/simulate/run alone on stdout, the warning format
scoped to :func:`main`, and no global matplotlib backend on import."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import pytest
import trimesh

from tribodem.cli import build_parser, main
from tribodem.errors import EXIT_FAILURE, TribodemError

ROOT = Path(__file__).resolve().parents[1]
QUICK = ROOT / "cases" / "quick.toml"
SMALL = [  # a bed that settles and turns in seconds (as tests/refdem/test_run_dir.py)
    "particles.shape=sphere",
    "particles.spheres=1",
    "particles.count=12",
    "run.duration=0.01",
    "run.settle_max_time=0.03",
    "run.dump_interval=0.005",
]


def _sets(values: list[str]) -> list[str]:
    return [a for v in values for a in ("--set", v)]


# --- seeds -------------------------------------------------------------------------------


def test_spheres_takes_seed_and_rng_is_a_deprecated_alias(tmp_path, capsys):
    args = build_parser().parse_args(["spheres", "m.stl", "--seed", "7"])
    assert args.seed == 7 and capsys.readouterr().err == ""
    assert build_parser().parse_args(["spheres", "m.stl"]).seed == 0
    args = build_parser().parse_args(["spheres", "m.stl", "--rng", "7"])
    err = capsys.readouterr().err
    assert args.seed == 7
    assert err == "tribodem spheres: warning: --rng is deprecated; use --seed\n"
    assert build_parser().parse_args(["shape", "sphere", "-o", "x.stl", "--seed", "7"]).seed == 7

    mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    mesh.apply_scale((1.2e-4, 1.0e-4, 0.8e-4))
    path = tmp_path / "e.stl"
    mesh.export(path)
    recs = []
    for flag, seed in (("--seed", "3"), ("--rng", "3"), ("--seed", "4")):
        argv = ["spheres", str(path), "-n", "2", "--seeds", "300", flag, seed, "--json"]
        assert main(argv) == 0
        recs.append(json.loads(capsys.readouterr().out)["spheres"])
    assert recs[0] == recs[1]  # the alias seeds the same sampling
    assert recs[0] != recs[2]  # and the seed is used


def test_the_seed_option_leaves_the_sphere_tree_cache_key_alone(tmp_path, monkeypatch):
    """`spheres --seed` is CLI glue: the cache key of a case's tree (case.geometry) hashes the
    sphere-tree sources only (spheretree/*.py, not cli/spheres.py) and the same text as
    before, and the CLI's --seed reaches the fit as the seed that key names."""
    import hashlib

    import numpy as np

    import tribodem.spheretree
    from tribodem.case import geometry as g
    from tribodem.case import load_case

    tree_dir = Path(tribodem.spheretree.__file__).parent
    h = hashlib.sha256()
    for path in sorted(tree_dir.glob("*.py")):
        h.update(path.name.encode() + path.read_bytes())
    assert g._spheretree_code_hash() == h.hexdigest()
    assert not (tree_dir / "spheres.py").exists()  # the CLI module is not hashed
    case = load_case(QUICK, overrides=["particles.spheres=2", "particles.sphere_seeds=300"])
    kind = case.particles[0]
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.5e-4)
    text = f"{g.CACHE_VERSION}|2|{kind.sphere_fit}|300|{case.seed}|{kind.sphere_min_radius!r}"
    key = hashlib.sha256(h.hexdigest().encode())
    key.update(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    key.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    key.update(text.encode())
    assert g._fit_key(mesh, kind, case.seed) == key.hexdigest()[:32]

    calls = []

    class Fitted(Exception):
        pass

    def spy(mesh, n, **kw):
        calls.append((n, kw))
        raise Fitted

    monkeypatch.setattr(tribodem.spheretree, "build_sphere_tree", spy)
    with pytest.raises(Fitted):
        g._fit_spheres(mesh, kind, case.seed, use_cache=False)
    path = tmp_path / "p.stl"
    mesh.export(path)
    argv = ["spheres", str(path), "-n", "2", "--fit", kind.sphere_fit, "--seeds", "300"]
    for flag in ("--seed", "--rng"):
        with pytest.raises(Fitted):
            main([*argv, flag, str(case.seed)])
    (n, fit), *cli = calls
    assert n == 2 and fit["rng"] == case.seed and fit["seeds"] == 300
    assert all(c == (n, {k: fit[k] for k in c[1]}) for c in cli) and len(cli) == 2


# --- warnings ------------------------------------------------------------------------------


def test_main_restores_warnings_formatwarning(monkeypatch, tmp_path):
    import tribodem.cli.describe as describe

    original = warnings.formatwarning
    seen = []

    def handler(args):
        seen.append(warnings.formatwarning)
        raise TribodemError("stop")

    monkeypatch.setattr(describe, "handler", handler)
    assert main(["describe", "x.stl"]) == EXIT_FAILURE
    assert seen and seen[0] is not original  # the CLI's one-line format while it ran
    assert seen[0]("m", UserWarning, "f.py", 1) == "tribodem: warning: m\n"
    assert warnings.formatwarning is original  # restored after an error
    assert main(["drum", "-o", str(tmp_path / "d.stl")]) == 0
    assert warnings.formatwarning is original  # and after success


def test_cli_prints_warnings_as_one_line(tmp_path):
    path = tmp_path / "big.stl"
    trimesh.creation.box((0.05, 0.05, 0.05)).export(path)  # 5 cm: the --scale warning
    proc = subprocess.run(
        [sys.executable, "-m", "tribodem.cli", "describe", str(path)],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0
    lines = [ln for ln in proc.stderr.splitlines() if "--scale" in ln]
    assert len(lines) == 1 and lines[0].startswith("tribodem: warning: ")
    assert "UserWarning" not in proc.stderr and "--scale" not in proc.stdout


# --- matplotlib ------------------------------------------------------------------------------


def test_importing_plot_keeps_the_backend_and_figures_save_headless(tmp_path):
    code = f"""
import sys
import matplotlib
before = matplotlib.get_backend()
import numpy as np
import tribodem.analysis.plot as plot
assert matplotlib.get_backend() == before, (before, matplotlib.get_backend())
assert "matplotlib.pyplot" not in sys.modules
fig = plot.figure_tau(np.linspace(0.0, 1.0, 5), np.linspace(0.0, 0.2, 5))
fig.savefig({str(tmp_path / "tau.png")!r}, dpi=50)
assert matplotlib.get_backend() == before
print(before)
"""
    env = dict(os.environ, MPLBACKEND="svg")  # a backend the old import switched to Agg
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().lower() == "svg"
    assert (tmp_path / "tau.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# --- --json and progress ---------------------------------------------------------------------


def test_deck_json_is_alone_on_stdout(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["deck", str(QUICK), "-o", str(run), *_sets(SMALL), "--json"]) == 0
    cap = capsys.readouterr()
    rec = json.loads(cap.out)  # the whole of stdout is one JSON object
    assert "wrote" in cap.err  # the text summary moved to stderr
    info = json.loads((run / "run.json").read_text())
    assert rec["run_dir"] == str(run) and rec["status"] == "rendered"
    for key in ("case_name", "engine", "timestep", "rotate_steps", "dump_steps", "natoms"):
        assert rec[key] == info[key]
    assert rec["natoms"] == 12
    # rotation steps cover the duration: round(0.01 s / dt)
    assert rec["rotate_steps"] == round(0.01 / rec["timestep"])
    assert rec["estimate"]["rotate_steps"] == rec["rotate_steps"]
    assert rec["estimate"]["steps"] == rec["estimate"]["settle_steps"] + rec["rotate_steps"]
    assert rec["estimate"]["nprocs"] == 1 and rec["estimate"]["wall_seconds"] > 0


def _probe_progress(monkeypatch):
    """Make the reference engine report one known progress line, then run as usual."""
    import tribodem.engine.reference as refrun

    real = refrun.simulate_reference

    def engine(run_dir, report=None, **kwargs):
        if report is not None:
            report("probe: progress line")
        return real(run_dir, report=report, **kwargs)

    monkeypatch.setattr(refrun, "simulate_reference", engine)


def test_run_reference_progress_on_stderr_and_json_with_the_fit(tmp_path, capsys, monkeypatch):
    _probe_progress(monkeypatch)
    run = tmp_path / "run"
    argv = ["run", str(QUICK), "-o", str(run), "--engine", "reference", *_sets(SMALL)]
    assert main([*argv, "--json"]) == 0
    cap = capsys.readouterr()
    rec = json.loads(cap.out)  # nothing but the JSON object on stdout
    assert "probe: progress line" in cap.err and "k_c" in cap.err  # analysis text on stderr
    info = json.loads((run / "run.json").read_text())
    fit = json.loads((run / "analysis" / "fit.json").read_text())
    assert rec["run_dir"] == str(run) and rec["engine"] == "reference" == info["engine"]
    assert rec["status"] == info["status"]
    assert rec["charge_start_step"] == info["charge_start_step"]
    assert rec["end_step"] == info["end_step"]
    assert rec["end_step"] - rec["charge_start_step"] == info["rotate_steps"]
    assert rec["wall_time"] == info["reference"]["wall_time"] and rec["nprocs"] == 1
    for key in ("k_c", "k_c_stderr", "sigma_inf", "sigma_0", "r2", "t_span", "ok", "message"):
        assert rec[key] == fit[key], key
    assert rec["fixed_sigma_inf"] == fit["fixed_sigma_inf"]

    # without --json: the result lines on stdout, the progress only on stderr
    assert main([*argv, "--force"]) == 0
    cap = capsys.readouterr()
    assert "probe: progress line" in cap.err and "probe" not in cap.out
    assert "simulated" in cap.out and "k_c" in cap.out


@pytest.mark.liggghts
def test_simulate_json_with_liggghts(tmp_path, capsys):
    from tribodem.engine import find_driver
    from tribodem.errors import EngineError

    try:
        find_driver()
    except EngineError as exc:
        pytest.skip(f"liggghts-tribo not built: {exc}")
    run = tmp_path / "run"
    assert main(["deck", str(QUICK), "-o", str(run), *_sets(SMALL), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["simulate", str(run), "--json"]) == 0
    cap = capsys.readouterr()
    rec = json.loads(cap.out)
    assert "simulated" in cap.err
    info = json.loads((run / "run.json").read_text())
    assert rec["status"] == "complete" == info["status"] and rec["engine"] == "liggghts"
    assert rec["charge_start_step"] == info["charge_start_step"]
    assert rec["end_step"] == info["end_step"]
    assert rec["end_step"] - rec["charge_start_step"] == info["rotate_steps"]
    assert rec["wall_time"] == info["wall_time"] and rec["nprocs"] == 1
    assert rec["resumed_from"] is None
