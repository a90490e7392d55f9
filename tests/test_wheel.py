"""The built wheel works without the checkout: Pepper, the catalog and the demo come from the package.

The wheel is built from a copy of the working tree's package files (``pip wheel --no-index
--no-build-isolation``: the installed setuptools builds it, nothing is downloaded), installed
with ``--no-deps`` into a fresh virtual environment outside the checkout that sees the
installed dependencies (``--system-site-packages``; run from a virtual environment, that
environment's site-packages through a ``.pth`` file, whose own ``.pth`` files, the editable
install among them, are not processed), and its ``rlfd-study`` is run from a temporary folder
with no study files but a YAML of its own.
"""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
import zipfile
from email.parser import Parser
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
BUNDLED = [
    "rlfd_study/data/robots/pepper/pepper.xml",
    "rlfd_study/data/robots/pepper/scene.xml",
    "rlfd_study/data/robots/pepper/correspondence.yaml",
    "rlfd_study/data/robots/pepper/robot.yaml",
    "rlfd_study/data/robots/nao/nao.xml",
    "rlfd_study/data/robots/nao/scene.xml",
    "rlfd_study/data/robots/nao/correspondence.yaml",
    "rlfd_study/data/robots/nao/robot.yaml",
    "rlfd_study/data/mocap/catalog.yaml",
    "rlfd_study/data/mocap/demo_wave.bvh",
    "rlfd_study/platforms/mturk/templates/question.xml",
    "rlfd_study/data/configs/study.yaml",
]
STUDY = """\
name: wheel-check
seed: 1
skills:
  wave: {file: demo_wave.bvh, stand_in: generated demo motion}
pilot: null
main: {skills: [wave]}
"""

pytestmark = [pytest.mark.slow, pytest.mark.timeout(900)]


def _run(
    cmd: list[str], cwd: Path, env: dict | None = None, timeout: float = 600
) -> subprocess.CompletedProcess:
    res = subprocess.run(
        [str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout
    )
    assert res.returncode == 0, (
        f"{' '.join(map(str, cmd))} exited {res.returncode}\n{res.stdout}\n{res.stderr}"
    )
    return res


def _build_wheel(tmp: Path) -> Path:
    """The wheel of a copy of pyproject.toml, README.md, LICENSE and rlfd_study/ (no build
    folder or egg-info written into the checkout)."""
    src = tmp / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(REPO / name, src / name)
    shutil.copytree(
        REPO / "rlfd_study", src / "rlfd_study", ignore=shutil.ignore_patterns("__pycache__", "*.pyc")
    )
    _run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-index",
            "--no-build-isolation",
            "-q",
            "-w",
            tmp / "dist",
            src,
        ],
        cwd=tmp,
    )
    (wheel,) = (tmp / "dist").glob("rlfd_study-*.whl")
    return wheel


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(wheel, venv, env, workdir): the wheel installed alone into a venv outside the checkout."""
    tmp = tmp_path_factory.mktemp("wheel")
    assert REPO not in tmp.parents
    wheel = _build_wheel(tmp)
    venv = tmp / "venv"
    _run([sys.executable, "-m", "venv", "--system-site-packages", "--without-pip", venv], cwd=tmp)
    py = venv / "bin" / "python"
    if (
        sys.prefix != sys.base_prefix
    ):  # run from a venv (make install's .venv): its packages are the installed ones
        site_dir = _run(
            [py, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"], cwd=tmp
        ).stdout.strip()
        Path(site_dir, "installed-environment.pth").write_text("\n".join(site.getsitepackages()) + "\n")
    env = {k: v for k, v in os.environ.items() if k not in ("RLFD_MOCAP_DIR", "PYTHONPATH", "VIRTUAL_ENV")}
    env.update(
        MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"), PATH=f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    )
    # the venv has no pip of its own; the installed pip (seen through the system site) installs into it
    _run(
        [py, "-m", "pip", "install", "-q", "--no-deps", "--no-index", "--force-reinstall", wheel],
        cwd=tmp,
        env=env,
    )
    work = tmp / "work"
    work.mkdir()
    return wheel, venv, env, work


def test_the_wheel_holds_the_package_data_and_declares_only_runtime_dependencies(installed):
    wheel = installed[0]
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
        meta = Parser().parsestr(
            zf.read(next(n for n in names if n.endswith(".dist-info/METADATA"))).decode()
        )
    missing = [f for f in BUNDLED if f not in names]
    assert not missing, f"not in the wheel: {missing}"
    sources = {
        p.relative_to(REPO).as_posix()
        for p in (REPO / "rlfd_study").rglob("*.py")
        if "__pycache__" not in p.parts
    }
    assert sources - names == set(), "modules left out of the wheel"
    assert meta["License-Expression"] == "GPL-3.0-or-later"
    runtime = [r for r in meta.get_all("Requires-Dist") if "extra ==" not in r]
    assert not [
        r
        for r in runtime
        if r.split(">")[0].split("=")[0].strip() in ("opencv-python-headless", "pingouin", "statsmodels")
    ], runtime
    assert any(r.startswith("mujoco") for r in runtime) and any(r.startswith("av") for r in runtime)


def test_every_module_imports_from_the_venv_not_the_checkout(installed):
    _, venv, env, work = installed
    modules = sorted(
        ".".join(p.relative_to(REPO).with_suffix("").parts).removesuffix(".__init__")
        for p in (REPO / "rlfd_study").rglob("*.py")
        if "__pycache__" not in p.parts
    )
    code = (
        "import importlib.util, sys, rlfd_study, rlfd_study.data as d\n"
        "print(rlfd_study.__file__)\nprint(d.DEMO_BVH)\n"
        "for m in sys.argv[1:]:\n    print(m, importlib.util.find_spec(m).origin)\n"
    )
    res = _run([venv / "bin" / "python", "-c", code, *modules], cwd=work, env=env)
    lines = res.stdout.splitlines()
    print(lines[0])  # rlfd_study.__file__ inside the venv
    site = venv.resolve()
    assert Path(lines[0]).resolve().is_relative_to(site), lines[0]
    assert Path(lines[1]).resolve().is_relative_to(site) and Path(lines[1]).is_file(), lines[1]
    outside = [ln for ln in lines[2:] if not Path(ln.split(" ", 1)[1]).resolve().is_relative_to(site)]
    assert not outside, outside


def test_render_one_renders_the_bundled_demo_outside_the_checkout(installed):
    av = pytest.importorskip("av")
    _, venv, env, work = installed
    (work / "study.yaml").write_text(STUDY)
    res = _run(
        [
            venv / "bin" / "rlfd-study",
            "render-one",
            "study.yaml",
            "--skill",
            "wave",
            "--mode",
            "AI",
            "--out",
            "wave.mp4",
            "--seconds",
            "1",
            "--size",
            "64x36",
        ],
        cwd=work,
        env=env,
    )
    assert "wrote wave.mp4: 30 frames, 64x36 at 30 fps" in res.stdout, res.stdout
    for sibling in ("wave.poster.png", "wave.sheet.png", "wave.scene.xml"):
        assert (work / sibling).is_file(), sibling
    with av.open(str(work / "wave.mp4")) as c:
        stream = c.streams.video[0]
        assert (stream.codec_context.name, stream.width, stream.height) == ("h264", 64, 36)
        assert sum(1 for _ in c.decode(stream)) == 30


def test_mocap_info_reads_the_bundled_bvh(installed):
    _, venv, env, work = installed
    demo = _run(
        [venv / "bin" / "python", "-c", "import rlfd_study.data as d; print(d.DEMO_BVH)"], cwd=work, env=env
    ).stdout.strip()
    res = _run([venv / "bin" / "rlfd-study", "mocap", "info", demo], cwd=work, env=env)
    assert Path(demo).resolve().is_relative_to(venv.resolve())
    assert "frames: 240  fps: 30  duration: 8.000 s" in res.stdout, res.stdout
    assert "lhumerus" in res.stdout  # the canonical CMU names resolve for the bundled skeleton


def test_init_writes_the_paper_study_and_config_prints_every_setting(installed):
    _, venv, env, work = installed
    res = _run([venv / "bin" / "rlfd-study", "init", "lab"], cwd=work, env=env)
    assert (work / "lab" / "configs" / "study.yaml").read_bytes() == (
        REPO / "configs" / "study.yaml"
    ).read_bytes()
    assert "rlfd-study validate lab/configs/study.yaml" in res.stdout, res.stdout
    res = subprocess.run(
        [venv / "bin" / "rlfd-study", "validate", "lab/configs/study.yaml"],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
    )
    assert res.returncode == 2 and res.stderr.count("download it with `rlfd-study mocap fetch`") == 4, (
        res.stderr
    )
    res = _run([venv / "bin" / "rlfd-study", "config", "--schema"], cwd=work, env=env)
    assert res.stdout == (REPO / "docs" / "SETTINGS.md").read_text(encoding="utf-8")
