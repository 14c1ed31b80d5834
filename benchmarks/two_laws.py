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
    python benchmarks/two_laws.py view RUN            # the views' run.json, refreshed
    tribodem analyse RUN && tribodem analyse RUN-fresh_area

``--area-share equal`` (with or without ``--law``) gives the second fix A_sp = A_p/N in a
run rendered with ``charge.area_share = "exposed"`` (it drops the ``a_sp_radius`` tables):
the two area shares on one trajectory, view ``RUN-equal``.

``--set charge.KEY=VALUE`` (repeatable) changes one more setting of the second fix whose
fix keyword has the case key's name (``gap_wall``, ``gap_particle``, ``k_s``,
``fresh_travel``, ``gain_cap``, ...): the keyword's value is replaced (or the keyword
added) and the view's ``case.toml`` gets the same value, so its analysis (σ_∞, the gain)
uses it. ``--set charge.contact_radius=particle`` writes the keyword's per-type radii
(each kind's D_v/2 from ``run.json``; ``sphere`` drops it). ``--set
charge.wall_travel=either`` writes ``wall_travel either`` and, when the deck turns the drum
by ``fix move/mesh``, ``mesh_rotation ID ω AXIS`` per turned mesh (``drum``, ``caps``) with
``run.json``'s ω and the move/mesh's axis, as the deck renderer does (``sphere`` drops both).
``--name SUFFIX`` names the view ``RUN-SUFFIX`` instead of the default. One second fix per run.

    python benchmarks/two_laws.py prepare RUN --set charge.gap_wall=1e-15 \
        --set charge.gap_particle=1e-15 --name nosat    # charging without saturation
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


SETTABLE = (
    "gap_wall",
    "gap_particle",
    "k_s",
    "fresh_travel",
    "gain_cap",
    "image_factor",
    "contact_radius",
    "wall_travel",
)
"""[charge] keys whose fix keyword has the same name (``--set``): one value each, but
``contact_radius`` (``sphere`` | ``particle``), whose keyword takes one radius per atom type
(:func:`contact_radius_keyword`), and ``wall_travel`` (``sphere`` | ``either``), which also
takes ``mesh_rotation`` on a turning drum (:func:`wall_travel_keywords`)."""


def contact_radius_keyword(rule: str, man: dict, path: Path) -> str | None:
    """The fix keyword's values for ``[charge] contact_radius = rule`` [m]: each particle
    type's D_v/2 from ``run.json`` ``particle_types`` and 0 for the drum's type (as
    ``deck.render.contact_radii``); ``"sphere"``: None (no keyword)."""
    if rule == "sphere":
        return None
    if rule != "particle":
        raise TwoLawsError(f"--set charge.contact_radius={rule}: use sphere or particle")
    kinds = man.get("particle_types", {})
    try:
        radii = [0.5 * float(kinds[str(t)]["dv"]) for t in range(1, len(kinds) + 1)]
    except (KeyError, TypeError, ValueError):
        raise TwoLawsError(f"{path}: particle_types lack 'dv'; render the run again") from None
    return " ".join(repr(r) for r in [*radii, 0.0])


_MOVE_MESH = re.compile(
    r"^fix \S+ all move/mesh mesh (\S+) rotate origin \S+ \S+ \S+ axis (\S+ \S+ \S+) period \S+$",
    re.M,
)
"""A ``fix move/mesh ... rotate`` line: group 1 the mesh ID, group 2 the axis (one per wall
mesh: ``drum``, and ``caps`` under separate end caps, docs/model.md#corners-of-a-mesh)."""


def wall_travel_keywords(rule: str, man: dict, deck: str, path: Path) -> list[str]:
    """The fix keywords of ``[charge] wall_travel = rule`` (docs/model.md#travel-over-the-wall):
    ``"sphere"``: none; ``"either"``: ``wall_travel either`` and, when ``deck`` turns the
    drum by ``fix move/mesh ... rotate``, ``mesh_rotation ID ω AXIS`` per turned mesh ID
    (``drum``, and ``caps`` under separate end caps) with ``run.json``'s drum ω [rad/s]
    (the value the deck renderer writes) and that fix's axis."""
    if rule == "sphere":
        return []
    if rule != "either":
        raise TwoLawsError(f"--set charge.wall_travel={rule}: use sphere or either")
    out = ["wall_travel either"]
    seen: set[str] = set()
    for move in _MOVE_MESH.finditer(deck):  # each mesh once (the deck repeats them on resume)
        if move.group(1) in seen:
            continue
        seen.add(move.group(1))
        try:
            omega = float(man["drum"]["omega"])
        except (KeyError, TypeError, ValueError):
            raise TwoLawsError(f"{path}: drum lacks 'omega'; render the run again") from None
        out.append(f"mesh_rotation {move.group(1)} {omega!r} {move.group(2)}")
    return out


def _set_keyword(block: str, key: str, value: str) -> str:
    """The fix block with ``key value`` (the keyword's value replaced, else the pair added
    after the first line)."""
    pat = rf"(?<=\s){re.escape(key)} \S+"
    if re.search(pat, block):
        return re.sub(pat, f"{key} {value}", block, count=1)
    return block.replace(" &\n", f" &\n    {key} {value} &\n", 1)


def add_second_fix(
    deck: str,
    law: str | None,
    path: Path = Path("in.tribodem"),
    area_share: str | None = None,
    settings: dict[str, str] | None = None,
) -> str:
    """``deck`` with ``fix tribo_b`` (law ``law``, or the first fix's; without the
    ``a_sp_radius`` tables if ``area_share == "equal"``; fix keywords ``settings`` set),
    its thermo columns and dumps."""
    if f"fix {FIX_B} " in deck:
        raise TwoLawsError(f"{path}: already has 'fix {FIX_B}'; render a fresh run")
    block = _fix_block(deck, path).group(0)
    second = block.replace("fix tribo all tribocharge", f"fix {FIX_B} all tribocharge", 1)
    if law is not None:
        second = re.sub(r" &\n\s*law \S+", "", second)  # the first fix's law, if any
        second = second.replace(" &\n", f" &\n    law {law} &\n", 1)
    if area_share == "equal":
        second = re.sub(r"^\s*a_sp_radius [^\n]*&\n", "", second, flags=re.M)
    for key, value in (settings or {}).items():
        if key == "contact_radius":
            second = re.sub(r" &\n\s*contact_radius [^&\n]*(?= &\n)", "", second)
            if value:
                second = second.replace(" &\n", f" &\n    contact_radius {value} &\n", 1)
        elif key == "wall_travel":  # value: the keywords, one a line ("": none)
            second = re.sub(r" &\n\s*(?:wall_travel|mesh_rotation) [^&\n]*(?= &\n)", "", second)
            for kw in reversed(value.splitlines()):
                second = second.replace(" &\n", f" &\n    {kw} &\n", 1)
        else:
            second = _set_keyword(second, key, value)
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


def _toml_value(value: str) -> str:
    """``value`` as a TOML literal: a number unquoted, anything else a basic string."""
    try:
        float(value)
    except ValueError:
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return value


def _set_key(text: str, table: str, key: str, value: str) -> str:
    """TOML text with ``[table] key = value`` (replaced within the table, else added;
    ``value`` written by :func:`_toml_value`)."""
    lit = _toml_value(value)
    m = re.search(rf"^\[{table}\]\n(.*?)(?=^\[|\Z)", text, re.M | re.S)
    if m is None:
        return f"{text.rstrip()}\n\n[{table}]\n{key} = {lit}\n"
    body = m.group(1)
    if re.search(rf"^{key} = ", body, re.M):
        body = re.sub(rf"^{key} = [^\n]*", lambda _: f"{key} = {lit}", body, count=1, flags=re.M)
    else:
        body = f"{key} = {lit}\n{body}"
    return text[: m.start(1)] + body + text[m.end(1) :]


def _suffix(law: str | None, area_share: str | None) -> str:
    return "-".join([*([law] if law else []), *(["equal"] if area_share == "equal" else [])])


def parse_settings(items: list[str] | None) -> dict[str, str]:
    """``["charge.KEY=VALUE", ...]`` → ``{KEY: VALUE}`` for the keys of :data:`SETTABLE`."""
    out: dict[str, str] = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        table, _, key = name.partition(".")
        if not sep or table != "charge" or key not in SETTABLE or not value or " " in value:
            raise TwoLawsError(
                f"--set {item}: give charge.KEY=VALUE with KEY one of {', '.join(SETTABLE)} "
                "(a fix keyword of the same name, one value)"
            )
        out[key] = value
    return out


def prepare(
    run: Path,
    law: str | None = None,
    area_share: str | None = None,
    settings: dict[str, str] | None = None,
    name: str | None = None,
) -> Path:
    """Add the second fix to ``run`` and write its view ``run``-``suffix``; returns the view.

    ``law``: the second fix's law (None: the first's); ``area_share = "equal"``: the second
    fix without the exposed-area tables (A_sp = A_p/N); ``settings``: [charge] keys set in
    the second fix and the view's case (:data:`SETTABLE`); ``name``: the view's suffix
    (default: the law and/or ``equal``, else the settings as ``key-value``)."""
    settings = dict(settings or {})
    deck_path, man_path = run / "in.tribodem", run / "run.json"
    if not deck_path.is_file() or not man_path.is_file():
        raise TwoLawsError(f"{run}: not a rendered run (no in.tribodem or run.json)")
    if law is not None and law not in LAWS:
        raise TwoLawsError(f"--law {law}: not a charge law; use one of {', '.join(LAWS)}")
    man = json.loads(man_path.read_text())
    charge = man.get("charge", {})
    if law is not None and charge.get("law", "collision") == law:
        raise TwoLawsError(f"{man_path}: the run already uses law {law}; pick the other law")
    if area_share is not None and area_share != "equal":
        raise TwoLawsError(f"--area-share {area_share}: only 'equal' (drop the exposed tables)")
    if area_share == "equal" and charge.get("area_share", "equal") != "exposed":
        raise TwoLawsError(f"{man_path}: area_share is already equal; render with exposed")
    if law is None and area_share is None and not settings:
        raise TwoLawsError("give --law, --area-share or --set: the second fix must differ")
    if name is None:
        name = _suffix(law, area_share) or "-".join(f"{k}-{v}" for k, v in settings.items())
    if not re.fullmatch(r"[A-Za-z0-9_.+-]+", name):
        raise TwoLawsError(f"--name {name!r}: use letters, digits and . _ + - only")
    if (run / "log.liggghts").exists():
        raise TwoLawsError(f"{run}: already simulated; add the second law before the first run")
    view_dir = run.with_name(f"{run.name}-{name}")
    if view_dir.exists():
        raise TwoLawsError(f"{view_dir}: exists; remove it first (nothing is overwritten)")
    keywords = dict(settings)
    if "contact_radius" in keywords:
        keywords["contact_radius"] = (
            contact_radius_keyword(settings["contact_radius"], man, man_path) or ""
        )
    deck = deck_path.read_text()
    if "wall_travel" in keywords:
        keywords["wall_travel"] = "\n".join(
            wall_travel_keywords(settings["wall_travel"], man, deck, man_path)
        )
    deck_path.write_text(add_second_fix(deck, law, deck_path, area_share, keywords))
    (run / DUMP_B).mkdir(exist_ok=True)
    view_dir.mkdir()
    for name in LINKS:
        (view_dir / name).symlink_to(Path("..") / run.name / name)
    (view_dir / "restart").mkdir()
    text = (run / "case.toml").read_text()
    if law is not None:
        text = _set_key(text, "charge", "law", law)
    if area_share is not None:
        text = _set_key(text, "charge", "area_share", area_share)
    for key, value in settings.items():
        text = _set_key(text, "charge", key, value)
    (view_dir / "case.toml").write_text(text)
    _write_view(run, view_dir, law, area_share, settings)
    return view_dir


def _write_view(
    run: Path,
    view_dir: Path,
    law: str | None,
    area_share: str | None,
    settings: dict[str, str] | None = None,
) -> None:
    man = json.loads((run / "run.json").read_text())
    charge = dict(man.get("charge", {}))
    if law is not None:
        charge["law"] = law
    if area_share is not None:
        charge["area_share"] = area_share
    for key, value in (settings or {}).items():
        try:
            charge[key] = float(value)
        except ValueError:
            charge[key] = value
    man["charge"] = charge
    man["dump_glob"] = f"{DUMP_B}/dump.*.txt"
    b = f"f_{FIX_B}["
    man["thermo_columns"] = {k: v.replace("f_tribo[", b) for k, v in man["thermo_columns"].items()}
    man["dump_columns"] = {k: v.replace("f_tribo[", b) for k, v in man["dump_columns"].items()}
    man["two_laws"] = {
        "trajectory": str(Path("..") / run.name),
        "fix": FIX_B,
        "law": law,
        "area_share": area_share,
        "settings": dict(settings or {}),
    }
    (view_dir / "run.json").write_text(json.dumps(man, indent=2) + "\n")


def views(run: Path) -> list[Path]:
    """Rewrite the ``run.json`` of every view of ``run`` from ``run``'s current one (status,
    steps, wall time) with the second fix's settings and column maps; returns the views."""
    out = []
    for view_dir in sorted(run.parent.glob(f"{run.name}-*")):
        old = view_dir / "run.json"
        if not old.is_file():
            continue
        man = json.loads(old.read_text())
        rec = man.get("two_laws")
        if not rec or rec.get("trajectory") != str(Path("..") / run.name):
            continue
        law = rec.get("law", man["charge"].get("law"))
        _write_view(run, view_dir, law, rec.get("area_share"), rec.get("settings"))
        out.append(view_dir)
    if not out:
        raise TwoLawsError(f"{run}: no two-laws view beside it; run 'prepare' first")
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    q = sub.add_parser("prepare", help="add a second fix to a rendered run (before simulate)")
    q.add_argument("run", type=Path)
    q.add_argument("--law", choices=LAWS, help="the second fix's law (default: the first's)")
    q.add_argument(
        "--area-share", choices=["equal"], help="the second fix with A_sp = A_p/N (no tables)"
    )
    q.add_argument(
        "--set",
        action="append",
        metavar="charge.KEY=VALUE",
        help=f"set a [charge] key in the second fix and its view ({', '.join(SETTABLE)})",
    )
    q.add_argument("--name", help="the view's suffix: RUN-NAME (default from the settings)")
    v = sub.add_parser("view", help="refresh the views of a run after simulate (their run.json)")
    v.add_argument("run", type=Path)
    v.add_argument("--law", help=argparse.SUPPRESS)  # accepted, unused (all views refresh)
    a = p.parse_args(argv)
    try:
        if a.cmd == "prepare":
            out = prepare(a.run, a.law, a.area_share, parse_settings(a.set), a.name)
            print(f"added fix {FIX_B} to {a.run}/in.tribodem; its view is {out}")
        else:
            for out in views(a.run):
                print(f"refreshed {out}/run.json")
    except TwoLawsError as exc:
        print(f"two_laws: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
