"""A case file (or OBJ mesh) that is not UTF-8 text is a one-line error naming the byte offset."""

from __future__ import annotations

import importlib.util

import pytest

from tribodem.case import load_case
from tribodem.cli import main
from tribodem.errors import EXIT_FAILURE, CaseError, MeshError

CASE = '[case]\nname = "enc"\ndescription = "{}"\n'


def _one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def test_latin1_case_file(tmp_path, capsys):
    path = tmp_path / "latin.toml"
    text = CASE.format("drum in a caf\u00e9")
    path.write_bytes(text.encode("latin-1"))
    offset = text.index("\u00e9")  # ASCII before it: byte offset = character offset
    assert main(["deck", str(path), "-o", str(tmp_path / "r")]) == EXIT_FAILURE
    line = _one_error_line(capsys.readouterr().err)
    assert f"{path}: not UTF-8 text (byte 0xe9 at offset {offset})" in line
    assert "iconv" in line and not (tmp_path / "r").exists()


def test_binary_case_file(tmp_path, capsys):
    path = tmp_path / "binary.toml"
    path.write_bytes(b"[case]\n\x00\x01\x02\xff\xfe" * 10)
    for cmd in (["deck", str(path), "-o", str(tmp_path / "r")], ["advise", str(path)]):
        assert main(cmd) == EXIT_FAILURE
        line = _one_error_line(capsys.readouterr().err)
        assert f"{path}: a binary file (NUL byte at offset 7), not a TOML case file" in line


def test_utf8_with_byte_order_mark_is_read(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + CASE.format("caf\u00e9").encode())
    with pytest.raises(CaseError) as exc:  # decodes; then fails validation, not decoding
        load_case(path)
    assert "UTF-8" not in str(exc.value) and "binary" not in str(exc.value)


def test_latin1_and_binary_obj_mesh(tmp_path):
    from tribodem.mesh.io import load_mesh

    obj = tmp_path / "latin.obj"
    obj.write_bytes("# caf\u00e9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".encode("latin-1"))
    with pytest.raises(MeshError, match=r"latin\.obj: OBJ is a text format, but byte 0xe9 at "
                       r"offset 5 is not UTF-8"):  # fmt: skip
        load_mesh(obj)
    obj.write_bytes(bytes(range(128, 256)))
    with pytest.raises(MeshError, match="byte 0x80 at offset 0"):
        load_mesh(obj)


def test_latin1_ascii_stl_names_the_byte(tmp_path):
    from tribodem.mesh.io import load_mesh

    stl = tmp_path / "latin.stl"
    text = "solid caf\u00e9\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
    stl.write_bytes((text + "vertex 0 1 0\nendloop\nendfacet\nendsolid\n").encode("latin-1"))
    if importlib.util.find_spec("charset_normalizer") is not None:
        pytest.skip("trimesh decodes Latin-1 text with charset_normalizer installed")
    with pytest.raises(MeshError, match=r"latin\.stl: .*byte 0xe9 at offset 9 is not UTF-8"):
        load_mesh(stl)
