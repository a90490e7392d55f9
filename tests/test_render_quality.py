"""Render quality settings: the FXAA edge filter and the settings reaching MuJoCo's scene."""
from __future__ import annotations

import numpy as np
import pytest

from rlfd_study.render.quality import ANTIALIAS, fxaa, msaa_samples, post_filter


def _staircase(h: int = 64, w: int = 64, slope: float = 0.3) -> np.ndarray:
    """A hard (aliased) dark-on-light edge of a shallow slope: the staircase FXAA is for."""
    img = np.full((h, w, 3), 220, np.uint8)
    for y in range(h):
        img[y, : int(10 + slope * y)] = 30
    return img


def test_fxaa_softens_an_aliased_edge_and_nothing_else():
    img = _staircase()
    out = fxaa(img)
    assert out.shape == img.shape and out.dtype == np.uint8
    changed = np.any(out != img, axis=2)
    assert changed.sum() > 20  # the staircase pixels got intermediate values
    inter = out[changed][:, 0]
    assert ((inter > 35) & (inter < 215)).mean() > 0.8
    # only pixels next to the edge change; flat areas keep their bytes
    edge = np.zeros_like(changed)
    for y in range(img.shape[0]):
        x = int(10 + 0.3 * y)
        edge[y, max(0, x - 3): x + 3] = True
    assert not (changed & ~edge).any()


def test_fxaa_leaves_faint_texture_and_is_deterministic():
    rng = np.random.default_rng(0)
    faint = (180 + rng.integers(0, 6, size=(48, 48, 3))).astype(np.uint8)  # like the floor's checker
    assert np.array_equal(fxaa(faint), faint)
    img = _staircase()
    assert np.array_equal(fxaa(img), fxaa(img.copy()))
    with pytest.raises(ValueError):
        fxaa(img[..., 0])


def test_antialias_names_map_to_samples_and_filters():
    assert set(ANTIALIAS) == {"fxaa", "msaa4", "none"}
    assert (msaa_samples("msaa4"), msaa_samples("fxaa"), msaa_samples("none")) == (4, 0, 0)
    assert (msaa_samples(True), msaa_samples(False)) == (4, 0)
    assert post_filter("fxaa") is fxaa and post_filter("msaa4") is None and post_filter(True) is None


def test_scene_carries_the_settings(repo):
    from rlfd_study.mocap.load import load_motion
    from rlfd_study.render.pipeline import default_actors, stimulus_scene

    motion = load_motion(repo / "mocap" / "demo_wave.bvh").resample(30.0).clip_seconds(0.0, 0.2)
    actors = default_actors(motion, 2.0)
    for antialias, shadow, samples in (("msaa4", 1024, 4), ("fxaa", 2048, 0)):
        scene = stimulus_scene(actors, "staged", width=320, height=180, distance_m=2.0,
                               antialias=antialias, shadow_size=shadow)
        assert scene.model.vis.quality.offsamples == samples
        assert scene.model.vis.quality.shadowsize == shadow
        assert f'shadowsize="{shadow}"' in scene.xml  # the written scene reproduces it


def test_study_config_reaches_the_renderer(repo, tmp_path):
    from rlfd_study.study.config import load_study

    cfg = load_study(repo / "configs" / "smoke.yaml")
    assert cfg.render.antialias == "fxaa"
    text = (repo / "configs" / "smoke.yaml").read_text().replace("  crf: 28\n", "  crf: 28\n  antialias: bogus\n")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("../mocap", str(repo / "mocap")))
    from rlfd_study.errors import InputError

    with pytest.raises(InputError) as err:
        load_study(bad)
    assert "antialias" in str(err.value)
