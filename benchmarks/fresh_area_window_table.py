"""The fresh-area budget table of the steady-flow windows (win-1e-4, win-1e-3, ...): differences of
the cumulative budget between a baseline snapshot (skips the first step's all-new contacts
and the restart transient) and the last common snapshot; per second of window.

usage: fresh_area_window_table.py BASE_T WIN_DIR...   -> markdown on stdout, window_budget.json
"""

import json
import sys
from pathlib import Path

base_t = float(sys.argv[1])
runs = sys.argv[2:]
snaps = {}
for r in runs:
    rows = [json.loads(x) for x in (Path(r) / "budget.jsonl").read_text().splitlines() if x.strip()]
    snaps[rows[0]["stiffness_scale"]] = rows
scales = sorted(snaps)
t_end = min(rows[-1]["window_time"] for rows in snaps.values())


def pick(rows, t):
    best = rows[0]
    for r in rows:
        if r["window_time"] <= t * (1 + 1e-6) + 1e-12:
            best = r
    return best


def diff(a, b, kind):
    A, B = a[kind], b[kind]
    d = {}
    for k in (
        "touching_steps",
        "new_episodes",
        "first_contacts",
        "far_recontacts",
        "continued_recontacts",
        "grow_new_far",
        "charge_new_far",
        "grow_at_recontact",
        "travel_at_recontact",
        "travel_coarse",
    ):
        d[k] = B[k] - A[k]
    for k in ("area", "charge"):
        for p in ("grow_new", "grow_continuing", "travel", "total"):
            d[f"{k}.{p}"] = B[k][p] - A[k][p]
    for k in ("far_gap", "continued_gap", "far_distance"):
        d[k] = [y - x for x, y in zip(A[k], B[k], strict=False)]
    return d


out = {"base_t": base_t, "t_end": t_end, "scales": {}}
print(f"window: {base_t:g} .. {t_end:g} s after the start dump (per second of window)\n")
for kind in ("wall", "pair"):
    table = {}
    for s in scales:
        a, b = pick(snaps[s], base_t), pick(snaps[s], t_end)
        span = b["window_time"] - a["window_time"]
        d = diff(a, b, kind)
        d["span_s"] = span
        d["dt"] = b["dt"]
        d["particle_charge_gain"] = b["particle_charge"] - a["particle_charge"]
        d["wall_s"] = b["wall_clock"] - a["wall_clock"]
        out["scales"].setdefault(str(s), {})[kind] = d
        table[s] = d
    print(f"#### {kind}\n")
    print("| per second of window | " + " | ".join(f"E x {s:g}" for s in scales) + " | ratio |")
    print("|" + "---|" * (len(scales) + 2))
    rows = [
        ("touching contact-seconds [s/s]", lambda d: d["touching_steps"] * d["dt"]),
        ("new episodes", lambda d: d["new_episodes"]),
        ("  far re-contacts (> 2a)", lambda d: d["far_recontacts"]),
        ("  first contacts", lambda d: d["first_contacts"]),
        ("continued re-contacts (<= 2a)", lambda d: d["continued_recontacts"]),
        ("fresh area, growth of new episodes [mm^2]", lambda d: d["area.grow_new"] * 1e6),
        ("  of it far re-contacts [mm^2]", lambda d: d["grow_new_far"] * 1e6),
        ("fresh area, growth within episodes [mm^2]", lambda d: d["area.grow_continuing"] * 1e6),
        ("  of it at re-contacts [mm^2]", lambda d: d["grow_at_recontact"] * 1e6),
        ("fresh area, travel [mm^2]", lambda d: d["area.travel"] * 1e6),
        ("  jitter-free travel (anchor 2a) [mm^2]", lambda d: d["travel_coarse"] * 1e6),
        ("fresh area, total [mm^2]", lambda d: d["area.total"] * 1e6),
        ("charge, growth of new episodes [pC]", lambda d: d["charge.grow_new"] * 1e12),
        ("charge, growth within episodes [pC]", lambda d: d["charge.grow_continuing"] * 1e12),
        ("charge, travel [pC]", lambda d: d["charge.travel"] * 1e12),
        ("charge, total [pC]", lambda d: d["charge.total"] * 1e12),
    ]
    for name, f in rows:
        vals = [f(table[s]) / table[s]["span_s"] for s in scales]
        ratio = f"{vals[-1] / vals[0]:.3f}" if vals[0] else ""
        print(f"| {name} | " + " | ".join(f"{v:,.4g}" for v in vals) + f" | {ratio} |")
    for name in ("far_gap", "continued_gap", "far_distance"):
        print(f"| {name} (counts) | " + " | ".join(str(table[s][name]) for s in scales) + " | |")
    print()
for s in scales:
    d = out["scales"][str(s)]["wall"]
    print(
        f"E x {s:g}: span {d['span_s']:.4g} s, particle charge gain "
        f"{d['particle_charge_gain'] * 1e12:.4g} pC, wall {d['wall_s']:.0f} s"
    )
Path("window_budget.json").write_text(json.dumps(out, indent=1))
