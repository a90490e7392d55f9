"""stimuli.csv: exact header, atomic writes, merge of shard manifests and its conflicts."""

from __future__ import annotations

import pytest

from rlfd_study.errors import InputError
from rlfd_study.study.manifest import COLUMNS, merge_manifests, read_manifest, write_manifest

HEADER_V2 = "stimulus_id,file,sha256,bytes,frames,fps,width,height,duration_s,phase,skill,mode,delay_s,camera,seed,inputs_sha256,role,clip,stand_in"
HEADER = HEADER_V2 + ",preset,pilot_sha256"


def test_header_and_round_trip(tmp_path, manifest_row):
    path = write_manifest(
        tmp_path / "stimuli.csv",
        [manifest_row("b00000000002"), manifest_row("a00000000001", phase="pilot", delay_s=2.0)],
    )
    lines = path.read_text().splitlines()
    assert lines[0] == HEADER == ",".join(COLUMNS)
    assert (
        lines[1].startswith("a00000000001,a00000000001.mp4,") and ",pilot,wave,AI,2.0,staged,1," in lines[1]
    )
    back = read_manifest(path)
    assert [r["stimulus_id"] for r in back] == ["a00000000001", "b00000000002"]
    assert back[0]["frames"] == 90 and back[0]["delay_s"] == 2.0 and back[0]["_line"] == 2
    assert [p.name for p in tmp_path.iterdir()] == ["stimuli.csv"]  # no temporary file left


def test_bad_manifest_names_file_and_line(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("stimulus_id,file\nx,y\n")
    with pytest.raises(InputError) as info:
        read_manifest(path)
    assert info.value.line == 1 and "expected the header" in str(info.value)
    path.write_text(HEADER + "\n" + ",".join(["x", "x.mp4", "s", "ten"] + ["1"] * 12) + "\n")
    with pytest.raises(InputError) as info:
        read_manifest(path)
    assert info.value.line == 2


def test_merge_rebases_paths_and_refuses_conflicts(tmp_path, manifest_row):
    (tmp_path / "a").mkdir()
    a = write_manifest(tmp_path / "a" / "s1.csv", [manifest_row("id1"), manifest_row("id2")])
    b = write_manifest(tmp_path / "s2.csv", [manifest_row("id2"), manifest_row("id3")])
    rows = merge_manifests([a, b], tmp_path / "stimuli.csv")
    assert sorted(r["stimulus_id"] for r in rows) == ["id1", "id2", "id3"]
    files = {r["stimulus_id"]: r["file"] for r in read_manifest(tmp_path / "stimuli.csv")}
    assert files["id1"] == "a/id1.mp4" and files["id3"] == "id3.mp4"
    c = write_manifest(tmp_path / "s3.csv", [manifest_row("id1", sha256="c" * 64)])
    with pytest.raises(InputError, match="id1 differs"):
        merge_manifests([tmp_path / "stimuli.csv", c], tmp_path / "bad.csv")
    assert not (tmp_path / "bad.csv").exists()


def test_extra_cells_and_non_utf8_are_errors_with_their_line(tmp_path, manifest_row):
    path = write_manifest(
        tmp_path / "stimuli.csv", [manifest_row("a00000000001"), manifest_row("b00000000002")]
    )
    good = path.read_text().splitlines()
    path.write_text("\n".join([good[0], good[1], good[2] + ",surplus"]) + "\n")
    with pytest.raises(InputError) as info:
        read_manifest(path)
    assert info.value.line == 3 and "1 more cell(s) than the header's 21 columns" in str(info.value)
    path.write_bytes(
        ("\n".join(good[:2]) + "\n").encode() + good[2].encode().replace(b"wave", b"w\xe4ve") + b"\n"
    )
    with pytest.raises(InputError) as info:
        read_manifest(path)
    assert info.value.line == 3 and "not UTF-8" in str(info.value)


def test_a_byte_order_mark_is_dropped_not_a_header_mismatch(tmp_path, manifest_row):
    """A stimuli.csv saved again by a spreadsheet starts with a UTF-8 byte-order mark."""
    path = write_manifest(tmp_path / "stimuli.csv", [manifest_row("a00000000001")])
    plain = read_manifest(path)
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes())
    assert read_manifest(path) == plain


def test_a_file_without_the_preset_columns_still_reads(tmp_path, manifest_row):
    """stimuli.csv written before preset and pilot_sha256 existed: those cells read empty."""
    path = write_manifest(tmp_path / "stimuli.csv", [manifest_row("a00000000001", preset="paper")])
    lines = path.read_text().splitlines()
    assert lines[1].endswith(",paper,")
    cut = len(",preset,pilot_sha256")
    old = [lines[0][:-cut], lines[1].rsplit(",", 2)[0]]
    assert old[0] == HEADER_V2
    path.write_text("\n".join(old) + "\n")
    (row,) = read_manifest(path)
    assert (row["preset"], row["pilot_sha256"], row["stand_in"]) == ("", "", "")
