"""The bundled demo motion: regenerating it gives the committed file; its joints resolve."""

from __future__ import annotations

import numpy as np

from rlfd_study.mocap.bvh import parse_bvh
from rlfd_study.mocap.load import load_motion
from rlfd_study.mocap.synthetic import demo_bvh_text


def test_regenerating_gives_the_committed_file(repo):
    committed = (repo / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh").read_text()
    fresh = demo_bvh_text()
    head_c, _, body_c = committed.partition("MOTION")
    head_f, _, body_f = fresh.partition("MOTION")
    assert head_c == head_f
    a, b = parse_bvh(committed, "committed"), parse_bvh(fresh, "fresh")
    # 4 decimals are written: allow a last-digit difference from another BLAS/libm only
    np.testing.assert_allclose(a.values, b.values, atol=1.5e-4, rtol=0)
    assert committed.count("\n") == fresh.count("\n")


def test_demo_is_a_waving_demonstration(repo):
    m = load_motion(repo / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh")
    assert m.fps == 30.0 and m.n_frames == 240 and m.duration == 8.0
    names = [
        "root",
        "head",
        "thorax",
        "lhumerus",
        "lradius",
        "lwrist",
        "lhand",
        "rhumerus",
        "rradius",
        "rwrist",
        "rhand",
        "lfemur",
        "rfemur",
        "lclavicle",
        "rclavicle",
        "ltoes",
    ]
    _, p = m.positions(names)
    ix = {n: i for i, n in enumerate(names)}
    t = m.times
    # standing: feet on the floor, human height
    assert abs(p[:, ix["ltoes"], 2]).max() < 0.03
    assert 1.55 < p[0, ix["head"], 2] < 1.8
    # left arm raised sideways to shoulder height (+y) around t = 2 s
    k = int(np.argmin(abs(t - 2.2)))
    assert p[k, ix["lhand"], 1] > 0.6 and abs(p[k, ix["lhand"], 2] - p[k, ix["lclavicle"], 2]) < 0.2
    # right arm forward (+x) around t = 4 s
    k = int(np.argmin(abs(t - 4.1)))
    assert p[k, ix["rhand"], 0] > 0.5
    # waving: the right hand above the head, swinging sideways, between 5.1 and 6.3 s
    w = (t > 5.1) & (t < 6.3)
    assert (p[w, ix["rhand"], 2] > p[w, ix["head"], 2]).all()
    assert np.ptp(p[w, ix["rhand"], 1]) > 0.15
    # the head turns (yaw) both ways
    yaw = m.local_rotation("upperneck").as_euler("ZYX")[:, 0]
    assert yaw.max() > 0.2 and yaw.min() < -0.2
