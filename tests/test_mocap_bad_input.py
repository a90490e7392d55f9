"""Bad MoCap input: one InputError naming file and line; mangled files never crash."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rlfd_study.errors import InputError
from rlfd_study.mocap.asf_amc import parse_amc, parse_asf, read_amc, to_motion
from rlfd_study.mocap.bvh import bvh_to_motion, parse_bvh, read_bvh
from rlfd_study.mocap.load import load_motion

FIX = Path(__file__).parent / "fixtures" / "mocap"
ASF_TEXT = (FIX / "tiny.asf").read_text()
AMC_TEXT = (FIX / "tiny.amc").read_text()
BVH_TEXT = (FIX / "tiny.bvh").read_text()
ASF = parse_asf(ASF_TEXT, "tiny.asf")


def _err(func, *args, **kwargs) -> InputError:
    with pytest.raises(InputError) as info:
        func(*args, **kwargs)
    return info.value


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_truncated_amc(tmp_path):
    f = _write(tmp_path, "t.amc", AMC_TEXT.rsplit("\n", 2)[0] + "\n")  # frame 2 loses "arm"
    e = _err(read_amc, f, FIX / "tiny.asf")
    assert e.file == str(f) and e.line == 10 and "lacks" in str(e) and "arm" in str(e)


@pytest.mark.parametrize(
    ("what", "line", "says"),
    [
        (("arm 30", "arm 3O"), 7, ["'3O'", "number"]),  # a garbled value
        (("up 0 0 0", "neck 0 0 0"), 6, ["'neck'", "not a bone of the ASF"]),
        (("up 0 0 90", "up 0 90"), 10, ["2 values", "3 dofs"]),  # fewer values than dofs
        (("root 1 2 3", "root nan 2 3"), 9, ["finite"]),
    ],
    ids=["garbled-value", "bone-missing-from-asf", "dof-count-mismatch", "nan"],
)
def test_bad_amc_line(tmp_path, what, line, says):
    f = _write(tmp_path, "b.amc", AMC_TEXT.replace(*what))
    e = _err(read_amc, f, FIX / "tiny.asf")
    assert e.line == line and all(s in str(e) for s in says), str(e)


def test_missing_asf(tmp_path):
    f = _write(tmp_path, "99_01.amc", AMC_TEXT)
    e = _err(load_motion, f)
    assert "99.asf" in str(e) and "--asf" in str(e)
    e = _err(load_motion, f, tmp_path / "nope.asf")
    assert "nope.asf" in str(e)


def test_bvh_channel_count_mismatch(tmp_path):
    f = _write(tmp_path, "c.bvh", BVH_TEXT.replace("1 2 3 0 0 90 0 0 0", "1 2 3 0 0 90 0 0"))
    e = _err(read_bvh, f, scale="cm")
    assert e.file == str(f) and e.line == 20 and "8 values" in str(e) and "9 channels" in str(e)


def test_bvh_truncated(tmp_path):
    f = _write(tmp_path, "t.bvh", BVH_TEXT.rsplit("\n", 2)[0] + "\n")
    e = _err(read_bvh, f, scale="cm")
    assert "truncated" in str(e) and "Frames: 2" in str(e)


def test_bvh_truncated_in_hierarchy(tmp_path):
    f = _write(tmp_path, "h.bvh", BVH_TEXT[:120])
    e = _err(read_bvh, f)
    assert e.file == str(f) and e.line is not None and "MOTION" in str(e)


def test_bvh_nan_and_inf(tmp_path):
    for bad in ("nan", "inf", "-inf"):
        f = _write(tmp_path, "n.bvh", BVH_TEXT.replace("1 2 3 0 0 90", f"1 {bad} 3 0 0 90"))
        e = _err(read_bvh, f, scale="cm")
        assert e.line == 20 and "finite" in str(e)


def test_non_finite_frame_rates(tmp_path):
    # a denormal frame time is positive but its rate (1 / 1e-320) is infinite
    f = _write(tmp_path, "t.bvh", BVH_TEXT.replace("Frame Time: 0.5", "Frame Time: 1e-320"))
    e = _err(read_bvh, f, scale="cm")
    assert "positive frame time" in str(e) and e.line == 18
    for fps in (float("inf"), float("nan"), 0.0):
        assert "frame rate" in str(_err(load_motion, FIX / "tiny.bvh", fps=fps))


def test_bvh_bad_channel_name(tmp_path):
    f = _write(tmp_path, "b.bvh", BVH_TEXT.replace("CHANNELS 3 Zrotation", "CHANNELS 3 Wrotation"))
    e = _err(read_bvh, f, scale="cm")
    assert e.line == 9 and "Wrotation" in str(e)


def test_empty_frame_range():
    m = read_bvh(FIX / "tiny.bvh", scale="cm")
    assert "empty" in str(_err(m.clip_frames, 1, 1))
    assert "empty" in str(_err(m.clip_seconds, 0.5, 0.5))


def test_unknown_suffix_and_missing_file(tmp_path):
    assert "unknown motion file type" in str(_err(load_motion, _write(tmp_path, "x.c3d", "")))
    e = _err(load_motion, tmp_path / "absent.bvh")
    assert "mocap fetch" in str(e) and "absent.bvh" in str(e)


# -- hypothesis: mangled files ----------------------------------------------------------
def _mangle(text: str, data) -> str:
    ops = data.draw(
        st.lists(
            st.sampled_from(["cut", "delete", "insert", "replace", "dupline", "dropline"]),
            min_size=1,
            max_size=4,
        )
    )
    for op in ops:
        n = len(text)
        i = data.draw(st.integers(0, max(n - 1, 0)))
        if op == "cut":
            text = text[:i]
        elif op == "delete":
            text = text[:i] + text[i + data.draw(st.integers(1, 8)) :]
        elif op == "insert":
            text = (
                text[:i]
                + data.draw(
                    st.sampled_from(
                        [
                            " ",
                            "\n",
                            "{",
                            "}",
                            "x",
                            "-",
                            "1e400",
                            "nan",
                            "9",
                            ":",
                            "#",
                            "\t",
                            "End Site",
                            "JOINT",
                        ]
                    )
                )
                + text[i:]
            )
        elif op == "replace" and n:
            text = text[:i] + data.draw(st.characters(codec="ascii")) + text[i + 1 :]
        else:
            lines = text.split("\n")
            k = data.draw(st.integers(0, max(len(lines) - 1, 0)))
            if op == "dupline":
                lines.insert(k, lines[k] if lines else "")
            elif lines:
                del lines[k]
            text = "\n".join(lines)
    return text


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_mangled_bvh_only_raises_input_error(data):
    text = _mangle(BVH_TEXT, data)
    try:
        m = bvh_to_motion(
            parse_bvh(text, "m.bvh"), "m.bvh", scale=data.draw(st.sampled_from([None, "cm", 0.5]))
        )
    except InputError as exc:
        assert exc.file == "m.bvh" or exc.problems[0].field == "scale"
        return
    assert np.isfinite(m.forward_kinematics()[0]).all()


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_mangled_amc_only_raises_input_error(data):
    text = _mangle(AMC_TEXT, data)
    try:
        root, dofs, deg = parse_amc(text, ASF, "m.amc")
        m = to_motion(ASF, root, dofs, deg, 120.0, "m.amc")
    except InputError as exc:
        assert exc.file == "m.amc" and exc.line is not None
        return
    assert np.isfinite(m.forward_kinematics()[0]).all()


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_mangled_asf_only_raises_input_error(data):
    text = _mangle(ASF_TEXT, data)
    try:
        asf = parse_asf(text, "m.asf")
        root, dofs, deg = parse_amc(AMC_TEXT, asf, "tiny.amc")
        to_motion(asf, root, dofs, deg, 120.0, "tiny.amc")
    except InputError as exc:
        assert exc.file in ("m.asf", "tiny.amc")
