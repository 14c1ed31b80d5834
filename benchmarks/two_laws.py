"""Two charge laws on one DEM trajectory: a second ``fix tribocharge`` in a rendered run.

The charge does not act on the particles (docs/model.md#condenser-model), so two
instances of ``fix tribocharge`` with different laws in one LIGGGHTS run give each law's
charging on the *same* trajectory: a paired comparison with no bed-to-bed scatter, for the
cost of one run plus the second fix's share of the step (~10-15 %). Checked on the sphere
case (E × 1e-4, 0.05 s): the first fix's charges and the trajectory are bit-identical to a
run without the second fix, and the second fix's charges and counts bit-identical to a
plain run of its law.

``prepare`` edits a freshly rendered run directory RUN (before its first ``tribodem
simulate``): after the deck's ``fix tribo`` block it adds ``fix tribo_b`` with ``law
LAW`` (all other keywords the same), its thermo columns at the end of the rotation phase's
``thermo_style`` and a dump ``post_b/dump.*.txt`` with the same columns as ``post/`` but the
second fix's, plus its final frame. It also writes RUN-LAW/, a *view* of RUN for the
second law: ``case.toml`` and ``run.json`` with ``charge.law = LAW`` and the column maps of
``fix tribo_b``, and symbolic links to RUN's log, dumps and markers, so that ``tribodem
analyse RUN-LAW`` fits the second law as if it had its own run. Simulate (and resume) RUN
as usual; analyse both.

    python benchmarks/two_laws.py prepare RUN --law fresh_area
    tribodem simulate RUN [--resume]
    python benchmarks/two_laws.py view RUN --law fresh_area   # the view's run.json, refreshed
    tribodem analyse RUN && tribodem analyse RUN-fresh_area
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

FIX_B = "tribo_b"
DUMP_B = "post_b"
LAWS = ("collision", "fresh_area")
LINKS = (
    "log.liggghts",
    "log.stdout",
    "charge_start.txt",
    "done.txt",
    DUMP_B,
    "particles",
    "drum.stl",
)


class TwoLawsError(RuntimeError):
    """A run directory that cannot take a second law (message names the file and the fix)."""


def _fix_block(deck: str, path: Path) -> re.Match[str]:
    m = re.search(r"^fix tribo all tribocharge .*?(?<!&)\n", deck, re.S | re.M)
    if m is None:
        raise TwoLawsError(f"{path}: no 'fix tribo all tribocharge' line; render the run first")
    return m


def add_second_fix(deck: str, law: str, path: Path = Path("in.tribodem")) -> str:
    """``deck`` with ``fix tribo_b`` (law ``law``), its thermo columns and its dumps added."""
    if f"fix {FIX_B} " in deck:
        raise TwoLawsError(f"{path}: already has 'fix {FIX_B}'; render a fresh run")
    block = _fix_block(deck, path).group(0)
    second = block.replace("fix tribo all tribocharge", f"fix {FIX_B} all tribocharge", 1)
    second = re.sub(r" &\n\s*law \S+", "", second)  # the first fix's law, if any
    second = second.replace(" &\n", f" &\n    law {law} &\n", 1)
    deck = deck.replace(block, block + second, 1)
    # thermo: the second fix's six global columns after the first's
    th = re.search(r"^thermo_style custom (.*f_tribo\[6\].*)$", deck, re.M)
    if th is None:
        raise TwoLawsError(f"{path}: no rotation-phase thermo_style with f_tribo[6]")
    extra = " ".join(f"f_{FIX_B}[{k}]" for k in range(1, 7))
    deck = deck.replace(th.group(0), f"{th.group(0)} {extra}", 1)
    # dumps: the same columns, the second fix's charge and counts
    dm = re.search(r"^dump dmp all custom (\d+) post/dump\.\*\.txt (.*)$", deck, re.M)
    fm = re.search(r"^dump_modify dmp (.*)$", deck, re.M)
    fin = re.search(r"^write_dump all custom post/dump\.\$\{end_step\}\.txt (.*)$", deck, re.M)
    if dm is None or fm is None or fin is None:
        raise TwoLawsError(f"{path}: no 'dump dmp', 'dump_modify dmp' or final write_dump line")
    cols = dm.group(2).replace("f_tribo[", f"f_{FIX_B}[")
    deck = deck.replace(
        fm.group(0),
        f"{fm.group(0)}\ndump dmpb all custom {dm.group(1)} {DUMP_B}/dump.*.txt {cols}\n"
        f"dump_modify dmpb {fm.group(1)}",
        1,
    )
    deck = deck.replace(
        fin.group(0),
        f"{fin.group(0)}\nwrite_dump all custom {DUMP_B}/dump.${{end_step}}.txt "
        + fin.group(1).replace("f_tribo[", f"f_{FIX_B}["),
        1,
    )
    return deck


def _view_case(text: str, law: str) -> str:
    """``case.toml`` text with ``charge.law = law`` (added to [charge] if absent)."""
    if re.search(r"^law = .*$", text, re.M):
        return re.sub(r'^law = "[^"]*"', f'law = "{law}"', text, count=1, flags=re.M)
    return re.sub(r"^\[charge\]\n", f'[charge]\nlaw = "{law}"\n', text, count=1, flags=re.M)


def prepare(run: Path, law: str) -> Path:
    """Add the second fix to ``run`` and write its view ``run``-``law``; returns the view."""
    deck_path, man_path = run / "in.tribodem", run / "run.json"
    if not deck_path.is_file() or not man_path.is_file():
        raise TwoLawsError(f"{run}: not a rendered run (no in.tribodem or run.json)")
    if law not in LAWS:
        raise TwoLawsError(f"--law {law}: not a charge law; use one of {', '.join(LAWS)}")
    man = json.loads(man_path.read_text())
    if man.get("charge", {}).get("law", "collision") == law:
        raise TwoLawsError(f"{man_path}: the run already uses law {law}; pick the other law")
    if (run / "log.liggghts").exists():
        raise TwoLawsError(f"{run}: already simulated; add the second law before the first run")
    view_dir = run.with_name(f"{run.name}-{law}")
    if view_dir.exists():
        raise TwoLawsError(f"{view_dir}: exists; remove it first (nothing is overwritten)")
    deck_path.write_text(add_second_fix(deck_path.read_text(), law, deck_path))
    (run / DUMP_B).mkdir(exist_ok=True)
    view_dir.mkdir()
    for name in LINKS:
        (view_dir / name).symlink_to(Path("..") / run.name / name)
    (view_dir / "restart").mkdir()
    (view_dir / "case.toml").write_text(_view_case((run / "case.toml").read_text(), law))
    return view(run, law)


def view(run: Path, law: str) -> Path:
    """(Re)write the view's ``run.json`` from ``run``'s current one (status, steps) with the
    second fix's law and column maps; returns the view directory."""
    view_dir = run.with_name(f"{run.name}-{law}")
    old = view_dir / "run.json"
    if not (view_dir / "case.toml").is_file():
        raise TwoLawsError(f"{view_dir}: no view; run 'prepare {run} --law {law}' first")
    if old.is_file() and "two_laws" not in json.loads(old.read_text()):
        raise TwoLawsError(f"{old}: not a two-laws view; refusing to overwrite it")
    man = json.loads((run / "run.json").read_text())
    man["charge"] = {**man.get("charge", {}), "law": law}
    man["dump_glob"] = f"{DUMP_B}/dump.*.txt"
    b = f"f_{FIX_B}["
    man["thermo_columns"] = {k: v.replace("f_tribo[", b) for k, v in man["thermo_columns"].items()}
    man["dump_columns"] = {k: v.replace("f_tribo[", b) for k, v in man["dump_columns"].items()}
    man["two_laws"] = {"trajectory": str(Path("..") / run.name), "fix": FIX_B}
    old.write_text(json.dumps(man, indent=2) + "\n")
    return view_dir


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    for name, text in (
        ("prepare", "add a second law to a rendered run (before its first simulate)"),
        ("view", "refresh the second law's view after simulate (its run.json)"),
    ):
        q = sub.add_parser(name, help=text)
        q.add_argument("run", type=Path)
        q.add_argument("--law", required=True, choices=LAWS)
    a = p.parse_args(argv)
    try:
        out = prepare(a.run, a.law) if a.cmd == "prepare" else view(a.run, a.law)
    except TwoLawsError as exc:
        print(f"two_laws: error: {exc}", file=sys.stderr)
        return 2
    if a.cmd == "prepare":
        print(f"added fix {FIX_B} (law {a.law}) to {a.run}/in.tribodem; its view is {out}")
    else:
        print(f"refreshed {out}/run.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
