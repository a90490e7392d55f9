"""`rlfd-study sbatch`: the script builders, and the smoke study through a real SLURM.

The cluster test starts a single-node SLURM on 127.0.0.1 (munged with its own key and
socket, slurmctld and slurmd from a minimal slurm.conf, state in a temporary directory,
free ports), runs ``submit.sh`` for an array of 2, waits for the array and the merge job,
checks the merged manifest and every video, requeues one finished task to see it resume
without rendering anything, and stops the daemons. It skips only where the Debian
packages ``slurm-wlm`` and ``munge`` are not installed (CI installs them: make slurm-deps).
"""

from __future__ import annotations

import os
import re
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from rlfd_study.cli import app
from rlfd_study.errors import InputError
from rlfd_study.study.slurm import SlurmOptions, merge_script, render_script, submit_script, write_slurm

REPO = Path(__file__).resolve().parents[1]
SMOKE = REPO / "configs" / "smoke.yaml"
DAEMONS = ("munged", "slurmctld", "slurmd", "sbatch", "squeue", "scontrol", "sinfo")


# -- the scripts, without a cluster -------------------------------------------------------


def test_render_script_maps_each_array_task_to_its_shard(tmp_path):
    opts = SlurmOptions(
        shards=3,
        partition="cpu",
        time="1:30:00",
        cpus=4,
        mem="8G",
        gpus=1,
        jobs=2,
        extra=("--account=lab", "#SBATCH --qos=long"),
        setup=("module load mesa",),
        python="/opt/venv/bin/python",
        env=(("MUJOCO_GL", "egl"), ("RLFD_MOCAP_DIR", "/data/cmu $x")),
    )
    text = render_script(Path("/s/study.yaml"), Path("/o/out"), opts)
    sbatch = [line for line in text.splitlines() if line.startswith("#SBATCH")]
    for want in (
        "--array=1-3",
        "--requeue",
        "--partition=cpu",
        "--time=1:30:00",
        "--cpus-per-task=4",
        "--mem=8G",
        "--gres=gpu:1",
        "--account=lab",
        "--qos=long",
        "--output=/o/out/slurm/logs/render-%A_%a.out",
    ):
        assert f"#SBATCH {want}" in sbatch, want
    body = text.split("set -euo pipefail", 1)[1]
    assert '--shard "${SLURM_ARRAY_TASK_ID}/3"' in body and "--jobs 2" in body
    assert body.index("module load mesa") < body.index("rlfd_study.cli render")
    assert "/opt/venv/bin/python -m rlfd_study.cli render /s/study.yaml --out /o/out" in body
    # the environment as it was, unless the job's own sets it; $ stays literal
    assert 'export RLFD_MOCAP_DIR="${RLFD_MOCAP_DIR:-/data/cmu \\$x}"' in body
    assert 'LP_NUM_THREADS="${LP_NUM_THREADS:-${SLURM_CPUS_PER_TASK:-1}}"' in body
    # bash itself reads it: no syntax error
    script = tmp_path / "r.sh"
    script.write_text(text)
    assert subprocess.run(["bash", "-n", str(script)]).returncode == 0


def test_cpu_only_has_no_gres_and_merge_waits_for_every_task():
    opts = SlurmOptions(shards=2, env=(("MUJOCO_GL", "egl"),))
    render = render_script(Path("/s/x.yaml"), Path("/o"), opts)
    assert "--gres" not in render and "--partition" not in render
    merge = merge_script(Path("/s/x.yaml"), Path("/o"), opts)
    assert (
        "manifest merge /o/stimuli.shard-1-of-2.csv /o/stimuli.shard-2-of-2.csv --out /o/stimuli.csv" in merge
    )
    assert merge.index("manifest merge") < merge.index("manifest check /o")
    assert "--array" not in merge and "--cpus-per-task=1" in merge
    submit = submit_script(Path("/o"), opts)
    assert "--dependency=afterok:${array}" in submit
    assert submit.index("render.sbatch") < submit.index("merge.sbatch")


@pytest.mark.parametrize(
    "change, field",
    [
        (dict(shards=0), "--shards"),
        (dict(time="2h"), "--time"),
        (dict(mem="lots"), "--mem"),
        (dict(partition="a b"), "--partition"),
        (dict(extra=("--x\n#SBATCH --y",)), "--sbatch"),
        (dict(extra=("account=lab",)), "--sbatch"),
        (dict(gpus=-1), "--gpus"),
        (dict(cpus=0), "--cpus"),
    ],
)
def test_bad_options_name_the_option(tmp_path, change, field):
    opts = SlurmOptions(**{"shards": 2, **change})
    with pytest.raises(InputError) as err:
        write_slurm(SMOKE, tmp_path, opts)
    assert err.value.problems[0].field == field
    assert not (tmp_path / "slurm" / "render.sbatch").exists()


def test_cli_writes_executable_scripts_and_refuses_empty_shards(tmp_path):
    runner = CliRunner()
    res = runner.invoke(app, ["sbatch", str(SMOKE), "--shards", "2", "--out", str(tmp_path), "--gpus", "1"])
    assert res.exit_code == 0, res.output
    for name in ("render.sbatch", "merge.sbatch", "submit.sh"):
        assert os.access(tmp_path / "slurm" / name, os.X_OK), name
    assert "#SBATCH --gres=gpu:1" in (tmp_path / "slurm" / "render.sbatch").read_text()
    assert f"{sys.executable} -m rlfd_study.cli" in (tmp_path / "slurm" / "render.sbatch").read_text()
    from rlfd_study.study.config import load_study
    from rlfd_study.study.plan import plan_study

    planned = len(plan_study(load_study(SMOKE), hash_inputs=False))
    res = runner.invoke(app, ["sbatch", str(SMOKE), "--shards", str(planned + 1), "--out", str(tmp_path)])
    assert res.exit_code == 2 and "--shards" in res.output and f"{planned} stimuli" in res.output


# -- a real single-node SLURM --------------------------------------------------------------


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def slurm_conf(root: Path, host: str, cpus: int, memory_mb: int, ports: tuple[int, int]) -> str:
    """A minimal slurm.conf: this host as the only node, at 127.0.0.1, everything under ``root``."""
    return f"""ClusterName=rlfdtest
SlurmctldHost={host}(127.0.0.1)
SlurmctldPort={ports[0]}
SlurmdPort={ports[1]}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={root}/munge.sock
StateSaveLocation={root}/state
SlurmdSpoolDir={root}/spool
SlurmctldPidFile={root}/slurmctld.pid
SlurmdPidFile={root}/slurmd.pid
SlurmctldLogFile={root}/slurmctld.log
SlurmdLogFile={root}/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
SwitchType=switch/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
MinJobAge=3600
NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} RealMemory={memory_mb} State=UNKNOWN
PartitionName=debug Nodes={host} Default=YES MaxTime=INFINITE State=UP
"""


def _pid(path: Path) -> int | None:
    try:
        return int(path.read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return None


def _alive(pid: int | None) -> bool:
    if pid is None:
        return False
    try:
        os.kill(pid, 0)
    except OSError:
        return False
    return True


@pytest.fixture(scope="module")
def slurm_cluster(tmp_path_factory):
    """SLURM_CONF of a running single-node cluster; the daemons are stopped afterwards."""
    missing = [d for d in DAEMONS if shutil.which(d) is None]
    if missing:
        pytest.skip(
            f"SLURM is not installed here ({', '.join(missing)} missing): "
            "apt-get install slurm-wlm munge (make slurm-deps; CI installs them)"
        )
    if os.geteuid() != 0:
        pytest.skip("a single-node SLURM needs root here (slurmd launches the jobs); CI runs as root")
    root = Path(tmp_path_factory.mktemp("slurm"))
    os.chmod(root, 0o755)  # munged wants its socket directory reachable
    (root / "state").mkdir()
    (root / "spool").mkdir()
    key = root / "munge.key"
    key.write_bytes(os.urandom(1024))
    os.chmod(key, 0o400)
    host = socket.gethostname().split(".")[0]
    mem_mb = max(1000, os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") // 2**20 // 2)
    conf = root / "slurm.conf"
    conf.write_text(slurm_conf(root, host, os.cpu_count() or 1, mem_mb, (_free_port(), _free_port())))
    env = {**os.environ, "SLURM_CONF": str(conf)}
    pids = {name: root / f"{name}.pid" for name in ("munged", "slurmctld", "slurmd")}
    try:
        subprocess.run(
            [
                "munged",
                "--force",
                f"--key-file={key}",
                f"--socket={root}/munge.sock",
                f"--pid-file={pids['munged']}",
                f"--log-file={root}/munged.log",
                f"--seed-file={root}/munged.seed",
            ],
            check=True,
            env=env,
        )
        subprocess.run(["slurmctld", "-i"], check=True, env=env)
        subprocess.run(["slurmd"], check=True, env=env)
        deadline = time.monotonic() + 60
        state = ""
        while time.monotonic() < deadline:
            state = subprocess.run(
                ["sinfo", "-h", "-o", "%T"], env=env, capture_output=True, text=True
            ).stdout.strip()
            if state == "idle":
                break
            time.sleep(0.5)
        else:
            logs = "\n".join(p.read_text()[-2000:] for p in root.glob("*.log"))
            pytest.fail(f"the SLURM node did not come up (state {state!r}):\n{logs}")
        yield env
    finally:
        subprocess.run(["scontrol", "shutdown"], env=env, capture_output=True)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and any(_alive(_pid(pids[n])) for n in ("slurmctld", "slurmd")):
            time.sleep(0.2)
        for path in pids.values():  # our own daemons only, by the pid each wrote
            pid = _pid(path)
            if _alive(pid):
                os.kill(pid, 15)


def _wait(env: dict, jobs: list[str], timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        out = subprocess.run(
            ["squeue", "-h", "-j", ",".join(jobs), "-o", "%i %T %r"], env=env, capture_output=True, text=True
        ).stdout.strip()
        if not out:
            return
        time.sleep(1.0)
    pytest.fail(f"SLURM jobs still queued after {timeout:.0f} s: {out}")


def _states(env: dict, job: str) -> list[tuple[str, str]]:
    """(JobState, ExitCode) of a job, one per array task."""
    text = subprocess.run(["scontrol", "show", "job", job], env=env, capture_output=True, text=True).stdout
    return re.findall(r"JobState=(\S+).*?ExitCode=(\S+)", text, flags=re.S)


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_smoke_study_through_a_slurm_array_and_merge(slurm_cluster, tmp_path):
    from rlfd_study.platforms import PLATFORMS
    from rlfd_study.study.config import load_study
    from rlfd_study.study.manifest import check_outputs, read_manifest
    from rlfd_study.study.plan import plan_study

    env = slurm_cluster
    out = tmp_path / "study"
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "rlfd_study.cli",
            "sbatch",
            str(SMOKE),
            "--shards",
            "2",
            "--out",
            str(out),
            "--cpus",
            "1",
            "--mem",
            "900M",
            "--time",
            "20",
        ],
        env=env,
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert res.returncode == 0, res.stderr
    sub = subprocess.run(
        [str(out / "slurm" / "submit.sh")], env=env, capture_output=True, text=True, cwd=tmp_path
    )
    assert sub.returncode == 0, sub.stderr
    array = re.search(r"render array job (\d+)", sub.stdout).group(1)
    merge = re.search(r"merge job (\d+)", sub.stdout).group(1)
    _wait(env, [array, merge], 600)

    logs = out / "slurm" / "logs"
    assert _states(env, array) == [("COMPLETED", "0:0")] * 2, [p.read_text() for p in logs.glob("render-*")]
    assert _states(env, merge) == [("COMPLETED", "0:0")], [p.read_text() for p in logs.glob("merge-*")]
    planned = len(plan_study(load_study(SMOKE), hash_inputs=False))
    shard_ids = [
        {r["stimulus_id"] for r in read_manifest(out / f"stimuli.shard-{i}-of-2.csv")} for i in (1, 2)
    ]
    assert not shard_ids[0] & shard_ids[1]  # each task rendered its own half
    assert sorted(len(ids) for ids in shard_ids) == [planned // 2, planned - planned // 2]
    rows = read_manifest(out / "stimuli.csv")
    assert len(rows) == planned
    assert sorted(r["stimulus_id"] for r in rows) == sorted(shard_ids[0] | shard_ids[1])
    done, problems = check_outputs(out, list(PLATFORMS.values()))
    assert not problems, problems
    merge_log = next(logs.glob(f"merge-{merge}.out")).read_text()
    assert f"{planned} stimuli from 2 manifests" in merge_log and f"{out}: ok" in merge_log
    for task in (1, 2):
        assert f"shard {task}/2 on" in (logs / f"render-{array}_{task}.out").read_text()

    # a requeued task resumes: it finds its videos done and renders nothing again
    videos = {p.name: p.stat().st_mtime_ns for p in (out / "videos").glob("*.mp4")}
    log1 = logs / f"render-{array}_1.out"
    before = log1.read_text()
    req = subprocess.run(["scontrol", "requeue", f"{array}_1"], env=env, capture_output=True, text=True)
    assert req.returncode == 0, req.stderr
    # slurmctld holds a requeued batch job back for a while (BeginTime in the future, as it
    # does on a real cluster, to let the node clean up); make it eligible now
    subprocess.run(
        ["scontrol", "update", f"JobId={array}_1", "StartTime=now"], env=env, capture_output=True, text=True
    )
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and log1.read_text().count("rendered ") < 2:
        time.sleep(1.0)
    _wait(env, [f"{array}_1"], 180)
    again = log1.read_text()[len(before) :]
    assert "restart 1" in again and f"rendered 0, skipped {len(shard_ids[0])} finished" in again, again
    assert {p.name: p.stat().st_mtime_ns for p in (out / "videos").glob("*.mp4")} == videos
