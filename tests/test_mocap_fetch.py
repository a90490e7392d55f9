"""Catalog, lock file and `mocap fetch` against a local HTTP server on 127.0.0.1."""

from __future__ import annotations

import functools
import http.server
import shutil
import threading
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from rlfd_study.errors import InputError
from rlfd_study.mocap.catalog import load_catalog
from rlfd_study.mocap.cli import app
from rlfd_study.mocap.fetch import fetch, sha256_of

PRESENT = ["124.asf", "124_01.amc", "126_10.bvh"]


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args, **kwargs) -> None:  # keep pytest output clean
        pass


@pytest.fixture()
def mirror(cmu_dir, tmp_path):
    """A flat copy of a few CMU files served over HTTP on 127.0.0.1 (ephemeral port)."""
    root = tmp_path / "mirror"
    root.mkdir()
    for name in PRESENT:
        shutil.copy(cmu_dir / name, root / name)
    (root / "124_09.amc").write_bytes((cmu_dir / "124_01.amc").read_bytes()[:5000])  # sha unknown in catalog
    handler = functools.partial(_QuietHandler, directory=str(root))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield root, f"http://127.0.0.1:{server.server_address[1]}/"
    server.shutdown()
    server.server_close()


def _test_catalog(repo, tmp_path, clips=("124_01", "126_10", "124_09")) -> Path:
    """The project's catalog restricted to clips whose files the mirror holds."""
    data = yaml.safe_load((repo / "rlfd_study" / "data" / "mocap" / "catalog.yaml").read_text())
    data["clips"] = {k: v for k, v in data["clips"].items() if k in clips}
    path = tmp_path / "cat" / "catalog.yaml"
    path.parent.mkdir()
    path.write_text(yaml.safe_dump(data))
    return path


def test_project_catalog(repo):
    cat = load_catalog(repo / "rlfd_study" / "data" / "mocap" / "catalog.yaml")
    assert {cat.for_skill(s).trial_id for s in ("boxing", "swimming", "frisbee", "rowing")} == {
        "13_17",
        "126_10",
        "124_09",
        "79_95",
    }
    stand_ins = {c.trial_id: c.stand_in_for for c in cat.clips.values() if c.stand_in_for}
    assert stand_ins == {"124_01": "frisbee", "126_03": "rowing"}
    assert "stand-in for frisbee" in cat.clips["124_01"].label
    assert "mocap.cs.cmu.edu" in cat.attribution and "NSF EIA-0196217" in cat.attribution
    assert cat.expected_sha256("13_17.amc").startswith("f024bfe3")
    assert cat.expected_sha256("124_09.amc") is None and cat.expected_sha256("79_95.amc") is None
    swim = cat.clips["126_10"]
    assert [f.name for f in swim.files] == ["126_10.bvh", "126_10.amc", "126.asf"]
    assert swim.files[0].server_path is None and swim.files[1].server_path == "126/126_10.amc"
    assert swim.frame_slice == (0, 1253)


def test_catalog_checksums_match_the_shared_clips(repo, cmu_dir):
    cat = load_catalog(repo / "rlfd_study" / "data" / "mocap" / "catalog.yaml")
    for name, entry in cat.files.items():
        if entry.sha256 and (cmu_dir / name).exists():
            assert sha256_of(cmu_dir / name) == entry.sha256, name


def test_clip_load_and_missing_clip_message(repo, cmu_dir, tmp_path):
    cat = load_catalog(repo / "rlfd_study" / "data" / "mocap" / "catalog.yaml")
    m = cat.clips["124_01"].load(cmu_dir)
    assert m.n_frames == 643
    with pytest.raises(InputError) as info:
        cat.for_skill("rowing").load(tmp_path)
    assert "79_95.amc" in str(info.value) and "rlfd-study mocap fetch" in str(info.value)


def test_fetch_downloads_verifies_skips_and_records(repo, tmp_path, mirror):
    _, url = mirror
    cat_path = _test_catalog(repo, tmp_path)
    dest = tmp_path / "dest"
    report = fetch(load_catalog(cat_path), dest, url)
    assert sorted(report.downloaded) == sorted(PRESENT + ["124_09.amc"])
    for name in PRESENT:
        assert sha256_of(dest / name) == load_catalog(cat_path).expected_sha256(name)
        assert (dest / name).stat().st_mode & 0o777 == 0o644  # shared data, not private temp files
    # 124_09's checksum was unknown: recorded in the lock file beside the catalog
    lock = cat_path.with_name("catalog.lock.yaml")
    assert report.recorded == ["124_09.amc"]
    assert yaml.safe_load(lock.read_text())["files"]["124_09.amc"]["sha256"] == sha256_of(dest / "124_09.amc")
    # the AMC alternative of the swimming BVH is not on the mirror: fine, the BVH is
    assert set(report.unavailable) == {"126_10.amc", "126.asf"}
    assert not list(dest.glob("*.part")) and not list(dest.glob(".*"))
    # second run: everything present and verified, nothing downloaded
    again = fetch(load_catalog(cat_path), dest, url)
    assert again.downloaded == [] and sorted(again.skipped) == sorted(PRESENT + ["124_09.amc"])


def test_fetch_refuses_a_tampered_file_and_leaves_nothing(repo, tmp_path, mirror):
    root, url = mirror
    data = bytearray((root / "124_01.amc").read_bytes())
    data[1000] ^= 1
    (root / "124_01.amc").write_bytes(bytes(data))
    cat_path = _test_catalog(repo, tmp_path, clips=("124_01",))
    dest = tmp_path / "dest"
    with pytest.raises(InputError) as info:
        fetch(load_catalog(cat_path), dest, url)
    assert "checksum mismatch" in str(info.value) and "124_01.amc" in str(info.value)
    assert not (dest / "124_01.amc").exists()
    assert sorted(p.name for p in dest.iterdir()) == ["124.asf"]  # the good file was kept


def test_lock_file_is_enforced_on_later_downloads(repo, tmp_path, mirror):
    root, url = mirror
    cat_path = _test_catalog(repo, tmp_path, clips=("124_09",))
    fetch(load_catalog(cat_path), tmp_path / "a", url)
    (root / "124_09.amc").write_bytes(b"changed upstream\n")
    with pytest.raises(InputError, match="checksum mismatch"):
        fetch(load_catalog(cat_path), tmp_path / "b", url)
    assert not (tmp_path / "b" / "124_09.amc").exists()


def test_fetch_from_a_file_url_mirror(repo, tmp_path, mirror):
    root, _ = mirror
    cat_path = _test_catalog(repo, tmp_path, clips=("124_01",))
    report = fetch(load_catalog(cat_path), tmp_path / "d", root.as_uri())
    assert sorted(report.downloaded) == ["124.asf", "124_01.amc"]


def test_fetch_cli(repo, tmp_path, mirror):
    root, url = mirror
    cat_path = _test_catalog(repo, tmp_path, clips=("124_01",))
    runner = CliRunner()
    res = runner.invoke(
        app, ["fetch", "--catalog", str(cat_path), "--base-url", url, "--dest", str(tmp_path / "d")]
    )
    assert res.exit_code == 0, res.output
    assert "downloaded 124_01.amc" in res.output and "mocap.cs.cmu.edu" in res.output
    res = runner.invoke(
        app, ["fetch", "--catalog", str(cat_path), "--base-url", url, "--dest", str(tmp_path / "d")]
    )
    assert res.exit_code == 0 and "0 downloaded, 2 already present" in res.output
    (root / "124.asf").write_text("tampered\n")
    res = runner.invoke(
        app, ["fetch", "--catalog", str(cat_path), "--base-url", url, "--dest", str(tmp_path / "e")]
    )
    assert res.exit_code == 2 and "checksum mismatch" in res.output
    assert not (tmp_path / "e" / "124.asf").exists()
    res = runner.invoke(
        app, ["fetch", "--catalog", str(cat_path), "--base-url", "ftp://x/", "--dest", str(tmp_path / "f")]
    )
    assert res.exit_code == 2 and "base URL" in res.output


class _TruncatingHandler(http.server.BaseHTTPRequestHandler):
    """Promises 100000 bytes, sends 10 and hangs up (a dropped connection mid-download)."""

    def do_GET(self) -> None:  # http.server's name
        self.send_response(200)
        self.send_header("Content-Length", "100000")
        self.end_headers()
        self.wfile.write(b"0123456789")
        self.wfile.flush()
        self.close_connection = True

    def log_message(self, *args, **kwargs) -> None:
        pass


def test_fetch_dropped_connection_is_one_clear_error_and_leaves_nothing(repo, tmp_path):
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _TruncatingHandler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        # 124_09's checksum is unknown: a truncated first download must not become its lock entry
        cat_path = _test_catalog(repo, tmp_path, clips=("124_01", "124_09"))
        dest = tmp_path / "dest"
        with pytest.raises(InputError, match="download failed") as info:
            fetch(load_catalog(cat_path), dest, f"http://127.0.0.1:{server.server_address[1]}/")
        assert "124_01.amc" in str(info.value) and "124_09.amc" in str(info.value)
        assert "checksum mismatch" not in str(info.value)
        assert list(dest.iterdir()) == []  # no partial file, under either name
        assert not cat_path.with_name("catalog.lock.yaml").exists()
    finally:
        server.shutdown()
        server.server_close()


def _closed_port() -> int:
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def test_fetch_offline_says_once_what_is_present_missing_and_what_next(repo, cmu_dir, tmp_path):
    cat_path = _test_catalog(repo, tmp_path, clips=("124_01", "124_09", "126_10"))
    dest = tmp_path / "dest"
    dest.mkdir()
    for name in ("124_01.amc", "124.asf"):  # 124_01 is complete; 124_09 shares the ASF, lacks its AMC
        shutil.copy(cmu_dir / name, dest / name)
    with pytest.raises(InputError) as info:
        fetch(load_catalog(cat_path), dest, f"http://127.0.0.1:{_closed_port()}/")
    text = str(info.value)
    assert text.count("cannot reach http://127.0.0.1:") == 1 and "urlopen error" not in text, text
    lines = text.splitlines()
    assert lines[-3] == f"present in {dest}: 124_01"
    assert lines[-2] == (
        "missing: 124_09 (frisbee): 124_09.amc + 124.asf; "
        "126_10 (swimming): 126_10.bvh or 126_10.amc + 126.asf"
    )
    assert lines[-1].startswith("next: run it again with a network") and "--base-url file://" in lines[-1]
    assert sorted(p.name for p in dest.iterdir()) == ["124.asf", "124_01.amc"]


def test_fetch_cli_with_the_bundled_catalog_keeps_its_lock_beside_the_clips(tmp_path, mirror, monkeypatch):
    _, url = mirror
    monkeypatch.delenv("RLFD_MOCAP_DIR", raising=False)
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(app, ["fetch", "--base-url", url, "--clip", "124_09"])
    assert res.exit_code == 0, res.output
    lock = tmp_path / "mocap" / "catalog.lock.yaml"  # default destination mocap/, not the installed package
    assert f"recorded  124_09.amc checksum in {Path('mocap') / 'catalog.lock.yaml'}" in res.output
    recorded = yaml.safe_load(lock.read_text())["files"]["124_09.amc"]["sha256"]
    assert recorded == sha256_of(tmp_path / "mocap" / "124_09.amc")
    assert "present in mocap: 124_09" in res.output
    from rlfd_study.data import MOCAP_DIR

    assert not (MOCAP_DIR / "catalog.lock.yaml").exists()
