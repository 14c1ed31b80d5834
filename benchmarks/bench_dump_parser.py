"""Throughput of the LIGGGHTS dump parser (tribodem.analysis.iter_dump_frames).

Writes a synthetic dump in the decks' column layout (2,400 primary spheres per frame,
the paper's 300 eight-sphere particles) into a temporary directory, as one file with
many frames and as one file per step, times a full parse of each and prints MB/s of
dump text. Optionally also times a gzip file and the whole ``tribodem analyse`` table
pipeline (no figures).

    python benchmarks/bench_dump_parser.py [--mb 300] [--atoms 2400] [--gzip] [--analyse]
                                           [--repeat 3]
"""

from __future__ import annotations

import argparse
import gzip
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from tribodem.analysis import iter_dump_frames
from tribodem.analysis.synthetic import format_frame


def _blocks(rng: np.random.Generator, n_atoms: int, n_distinct: int = 6) -> list[bytes]:
    """A few distinct atom blocks (text after the header), reused frame after frame."""
    out = []
    for _ in range(n_distinct):
        d = np.empty((n_atoms, 13))
        d[:, 0] = rng.permutation(n_atoms) + 1
        d[:, 1] = (d[:, 0] - 1) // 8 + 1
        d[:, 2] = 1
        d[:, 3:6] = rng.uniform(-1.5e-3, 1.5e-3, (n_atoms, 3))
        d[:, 6:9] = rng.normal(0, 1e-2, (n_atoms, 3))
        d[:, 9] = 5.56e-5
        d[:, 10] = rng.normal(1e-15, 5e-16, n_atoms)
        d[:, 11:13] = rng.integers(0, 500, (n_atoms, 2))
        text = format_frame(0, d)
        out.append(text[text.index(b"ITEM: ATOMS") :])
    return out


def _header(step: int, n_atoms: int) -> bytes:
    return (
        f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n_atoms}\n"
        "ITEM: BOX BOUNDS ff ff ff\n" + "-0.0025 0.0025\n-0.0015 0.0015\n" * 1 + "-0.0015 0.0015\n"
    ).encode()


def write_dumps(root: Path, mb: float, n_atoms: int, rng: np.random.Generator) -> tuple[int, int]:
    """Write ``all.txt`` (many frames) and ``post/dump.<step>.txt``; return (frames, bytes)."""
    blocks = _blocks(rng, n_atoms)
    (root / "post").mkdir()
    n_frames = max(1, int(mb * 1e6 / (len(blocks[0]) + 120)))
    size = 0
    with (root / "all.txt").open("wb") as big:
        for k in range(n_frames):
            step = 1000 * k
            text = _header(step, n_atoms) + blocks[k % len(blocks)]
            big.write(text)
            (root / f"post/dump.{step}.txt").write_bytes(text)
            size += len(text)
    return n_frames, size


ANALYSIS_COLUMNS = ["id", "mol", "type", "x", "y", "z", "f_tribo[1]"]
"""The columns ``tribodem analyse`` parses."""


def time_parse(paths, label: str, nbytes: int, columns=None, repeat: int = 1) -> float:
    """Parse everything ``repeat`` times; report the fastest pass (least disturbed)."""
    best = (float("inf"), float("inf"))
    n = 0
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        n = 0
        for frame in iter_dump_frames(paths, columns=columns):
            n += 1
            assert frame.natoms > 0
        best = min(best, (time.perf_counter() - t0, time.process_time() - c0))
    _report(label, n, nbytes, *best)
    return nbytes / 1e6 / best[0]


def _report(label: str, n: int, nbytes: int, wall: float, cpu: float) -> None:
    """One line: wall-clock MB/s, and MB per CPU second (less sensitive to a busy machine)."""
    print(
        f"{label:<34} {n:6d} frames {nbytes / 1e6:8.1f} MB {wall:7.2f} s "
        f"{nbytes / 1e6 / wall:8.1f} MB/s wall {nbytes / 1e6 / cpu:8.1f} MB/s CPU"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mb", type=float, default=300.0, help="dump size in MB (default 300)")
    ap.add_argument("--atoms", type=int, default=2400, help="atoms per frame (default 2400)")
    ap.add_argument("--gzip", action="store_true", help="also time a gzip copy")
    ap.add_argument("--analyse", action="store_true", help="also time analyse_run (tables)")
    ap.add_argument("--repeat", type=int, default=3, help="passes per layout, best kept (3)")
    args = ap.parse_args()
    rng = np.random.default_rng(2015)
    with tempfile.TemporaryDirectory(prefix="bench_dump_") as tmp:
        root = Path(tmp)
        t0 = time.perf_counter()
        n_frames, size = write_dumps(root, args.mb, args.atoms, rng)
        print(
            f"wrote {n_frames} frames x {args.atoms} atoms ({size / 1e6:.1f} MB per layout) "
            f"in {time.perf_counter() - t0:.1f} s"
        )
        rep = args.repeat
        time_parse(root / "all.txt", "one file, many frames", size, repeat=rep)
        steps = sorted(root.glob("post/dump.*.txt"), key=lambda p: int(p.name.split(".")[1]))
        time_parse(steps, "one file per step", size, repeat=rep)
        time_parse(
            root / "all.txt", "many frames, 7 analysis columns", size, ANALYSIS_COLUMNS, repeat=rep
        )
        time_parse(steps, "per step, 7 analysis columns", size, ANALYSIS_COLUMNS, repeat=rep)
        if args.gzip:
            with (
                (root / "all.txt").open("rb") as src,
                gzip.open(root / "all.txt.gz", "wb", compresslevel=1) as dst,
            ):
                while chunk := src.read(1 << 24):
                    dst.write(chunk)
            time_parse(root / "all.txt.gz", "gzip, many frames (MB of text)", size, repeat=rep)
        if args.analyse:
            from tribodem.analysis.pipeline import analyse_run

            manifest = {
                "case_name": "bench",
                "dump_glob": "post/dump.*.txt",
                "timestep": 1e-6,
                "charge_start_step": 0,
                "log": "log.liggghts",
                "particle_types": {"1": {"area": 3.63e-7, "mass": 2.76e-8, "nspheres": 8}},
            }
            (root / "run.json").write_text(json.dumps(manifest))
            import warnings

            t0, c0 = time.perf_counter(), time.process_time()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # no log in this synthetic run
                analyse_run(root, figures=False)
            _report(
                "analyse_run (tables, no figures)",
                n_frames,
                size,
                time.perf_counter() - t0,
                time.process_time() - c0,
            )


if __name__ == "__main__":
    main()
