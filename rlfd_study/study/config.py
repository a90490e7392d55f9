"""The study YAML, validated with pydantic: the one contract between the layers.

``load_study(path)`` returns a :class:`StudyConfig` or raises :class:`InputError` listing
every problem at once, each with its file, line and field: pydantic's error locations are
mapped back to YAML lines through the composed node tree (:class:`rlfd_study.yamlload.LineMap`),
and the cross-field checks that need no file (skills referenced by the pilot and main study, delays
that are whole frames, duplicates) run even when another section is invalid.

The schema is a leaf of the study layer: the checks that look outside the YAML (clips,
counterbalancing) are :mod:`rlfd_study.study.validation`'s. Relative paths in the file are
resolved against the directory of the YAML file (see :func:`StudyConfig.resolve`).
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path
from types import UnionType
from typing import TYPE_CHECKING, Annotated, Any, Literal, Union, cast, get_args, get_origin

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationInfo,
    field_validator,
    model_validator,
)

from rlfd_study.choices import (  # re-exported: the layers above read them beside the models
    CUE_LETTER as CUE_LETTER,
)
from rlfd_study.choices import (
    FROM_PILOT,
    LIKERT_POINTS,
    MODES,
    Antialias,
    CameraPreset,
    Cue,
    EngagementPreset,
    FromPilot,
    GazeController,
    GazeSelection,
    ImitationMethod,
    ImitationStyle,
    ItemKind,
    LengthUnit,
    Measure,
    Mode,
    NModeHead,
    Noise,
    Phase,
    PlatformName,
    ScaleUnit,
    SupportChoice,
    TorsoReference,
    UpAxis,
    YesNo,
)
from rlfd_study.choices import (
    PHASES as PHASES,
)
from rlfd_study.engagement.settings import (
    DEFAULT_ENGAGEMENT,
    DEFAULT_FILTER,
    DEFAULT_GAZE,
    DEFAULT_IMITATION,
    ONE_FILTER,
)
from rlfd_study.errors import InputError, Problem, did_you_mean
from rlfd_study.mocap.names import CMU_BONES as _CMU_BONE_ORDER
from rlfd_study.yamlload import LineMap, load_with_lines, number_form_hint, pydantic_message
from rlfd_study.yamlload import dotted as _dotted

if TYPE_CHECKING:
    from pydantic_core import ErrorDetails

#: render.fps when the study does not say (also trace's rate for a motion file)
DEFAULT_FPS = 30.0
#: the study seed when the study does not say (also trace's seed for a motion file)
DEFAULT_SEED = 0
#: main.delay when the study does not say (also trace's delay without a main phase)
DEFAULT_MAIN_DELAY_S = 1.0

# the engagement defaults have one home, the engagement layer's settings dataclasses: the
# schema's fields take them from there (descriptions and bounds stay here)
_FILTER, _IMITATION, _GAZE, _ENGAGEMENT = DEFAULT_FILTER, DEFAULT_IMITATION, DEFAULT_GAZE, DEFAULT_ENGAGEMENT


#: the longest file or folder name most file systems take (bytes, NAME_MAX)
MAX_NAME_BYTES = 255
#: the longest path of a setting (bytes, PATH_MAX)
MAX_PATH_BYTES = 4096
#: the longest any time constant, dwell or duration of the engagement and staging settings may be
#: (seconds): far longer than a stimulus needs, short enough that frame counts stay small numbers
MAX_SETTING_S = 60.0
#: the farthest anything on the stage (a camera, a prop) may be from the instructor's start (m)
MAX_STAGE_M = 100.0
#: the largest frame number a clip's range may name (a day at 1,000 Hz)
MAX_FRAME = 86_400_000
#: the longest text answer a survey may require, in characters
MAX_CHARS = 10_000


_UNIONS = (Union, UnionType)


def _numeric(annotation) -> bool:
    return annotation in (int, float)


def _bool_as_number(value, annotation) -> bool:
    """Whether ``value`` holds a boolean where ``annotation`` wants a number (pydantic's lax
    mode would read true as 1), at any depth of lists, tuples and dict values."""
    origin, args = get_origin(annotation), get_args(annotation)
    if origin is Annotated:
        return _bool_as_number(value, args[0])
    if isinstance(value, bool):
        members = args if origin in _UNIONS else (annotation,)
        takes_bool = any(
            m is bool or m is Any or (get_origin(m) is Literal and value in get_args(m)) for m in members
        )
        return not takes_bool and any(_numeric(m) for m in members)
    if origin in _UNIONS:
        return all(_bool_as_number(value, m) for m in args) if args else False
    if isinstance(value, (list, tuple)) and origin in (list, tuple):
        if origin is tuple and args and args[-1] is not Ellipsis:
            return any(_bool_as_number(v, a) for v, a in zip(value, args))
        return any(_bool_as_number(v, args[0]) for v in value) if args else False
    if isinstance(value, dict) and origin is dict and len(args) == 2:
        return any(_bool_as_number(v, args[1]) for v in value.values())
    return False


def _path_problem(path: str) -> str | None:
    """What no file system takes in a path: a NUL byte, a name over NAME_MAX or a path over PATH_MAX bytes."""
    if "\0" in path:
        return "a path cannot hold a NUL byte (\\0)"
    raw = os.fsencode(path)
    if len(raw) > MAX_PATH_BYTES:
        return f"the path is {len(raw):,} bytes long; file systems take at most {MAX_PATH_BYTES:,}"
    longest = max(raw.split(b"/"), key=len)
    if len(longest) > MAX_NAME_BYTES:
        return (
            f"a file or folder name of {len(longest):,} bytes ({longest[:20].decode(errors='replace')}...); "
            f"file systems take at most {MAX_NAME_BYTES}"
        )
    return None


def _checked_path(path: str | None) -> str | None:
    """A path setting's validator: refuses what no file system takes (:func:`_path_problem`)."""
    problem = None if path is None else _path_problem(path)
    if problem:
        raise ValueError(problem)
    return path


class _Strict(BaseModel):
    # allow_inf_nan=False: a .nan or .inf (a delay, a frame rate) is a schema error with its
    # line, not a crash in the whole-frame checks
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @field_validator("*", mode="before")
    @classmethod
    def _no_bool_as_number(cls, value, info: ValidationInfo):
        """true/false is not a number: pydantic's lax mode would read ``crf: true`` as 1."""
        field = cls.model_fields.get(info.field_name or "")
        if field is not None and _bool_as_number(value, field.annotation):
            raise ValueError("expected a number, got a boolean (true/false)")
        return value


class SupportBox(_Strict):
    """A prop (bench, box, seat) standing on the floor under a performer."""

    pos: tuple[float, float] = Field(
        description="centre on the floor [x, y], meters (instructor starts at 0, 0)"
    )
    size: tuple[float, float, float] = Field(
        description="[length x, width y, height z], meters (its top carries the body)"
    )

    @field_validator("pos")
    @classmethod
    def _on_stage(cls, v: tuple[float, float]) -> tuple[float, float]:
        if max(map(abs, v)) > MAX_STAGE_M:
            raise ValueError(f"must be within {MAX_STAGE_M:g} m of the instructor's start, got {list(v)}")
        return v

    @field_validator("size")
    @classmethod
    def _positive(cls, v: tuple[float, float, float]) -> tuple[float, float, float]:
        if min(v) <= 0 or max(v) > MAX_STAGE_M:
            raise ValueError(f"every size must be positive and at most {MAX_STAGE_M:g} m, got {list(v)}")
        return v


class SkillConfig(_Strict):
    """One skill: which clip, which part of it, which joints the attention tracks, how it is staged."""

    clip: str | None = Field(None, description="trial id in the mocap catalog, e.g. '13_17'")
    file: str | None = Field(None, description="motion file (AMC or BVH), relative to mocap.dir")
    asf: str | None = Field(None, description="ASF skeleton for an AMC file, relative to mocap.dir")
    up: UpAxis | None = Field(
        None,
        description="BVH up axis (mocap helper); default: detected from the "
        "skeleton, head above hips and feet below (`rlfd-study mocap info` shows it)",
    )
    scale: float | ScaleUnit | None = Field(
        None,
        description="BVH length unit (mocap helper): meters per file unit or a unit name; default: from the "
        "figure's stature (`rlfd-study mocap info` says which unit and why)",
    )
    description: str = ""
    stand_in: str | None = Field(None, description="label shown wherever a stand-in clip is used")
    frames: tuple[int, int] | None = Field(
        None,
        description="source frames [first, last], 1-based and inclusive as CMU numbers them, at the "
        "clip's own rate; default: the catalog's range (whole file for an explicit file)",
    )
    start_s: float = Field(0.0, ge=0, le=86400, description="seconds into the frame range (at most a day)")
    end_s: float | None = Field(None, gt=0, le=86400, description="end in seconds into the frame range")
    repeat: int = Field(1, ge=1, le=100, description="play the clip this many times (at most 100)")
    tracked: list[str] = Field(
        default_factory=list, description="joints (CMU bone names) tracked by attention"
    )
    # staging (rlfd_study.mocap.loop, rlfd_study.render.support): the instructor demonstrates
    # TO the robot, so by default it stays in front of it, facing it, on a visible support
    in_place: bool = Field(
        True,
        description="performed in place: the instructor stays within area_m of the start "
        "and faces the robot (heading within max_heading_deg of +x); false for a travelling skill",
    )
    area_m: float = Field(
        0.5, ge=0.01, le=20, description="in-place area: largest distance of the root from the start (m)"
    )
    max_heading_deg: float = Field(
        30.0, ge=0.1, le=180, description="in-place: largest slow turn away from the robot"
    )
    blend_s: float = Field(
        0.5,
        gt=0,
        le=MAX_SETTING_S,
        description="cross-fade at each loop seam (widened until the seam is no "
        "faster than the clip's own 99th-percentile motion)",
    )
    support: SupportChoice | SupportBox = Field(
        "auto",
        description="what carries a lying or seated performer: auto (a box under the torso or pelvis, "
        "from the motion), none, or a box {pos: [x, y], size: [lx, ly, h]}",
    )
    camera: CameraPreset | None = Field(
        None, description="this skill's camera preset (default: render.camera), the same for every mode"
    )
    camera_note: str = Field(
        "", description="why this skill's camera is what it is (e.g. a face-down performer)"
    )

    @model_validator(mode="after")
    def _clip_or_file(self) -> SkillConfig:
        if not self.clip and not self.file:
            raise ValueError("a skill needs either 'clip' (a catalog trial) or 'file'")
        if self.end_s is not None and self.end_s <= self.start_s:
            raise ValueError(f"end_s ({self.end_s}) must be after start_s ({self.start_s})")
        return self

    _paths = field_validator("file", "asf")(_checked_path)

    @field_validator("scale")
    @classmethod
    def _positive_scale(cls, v: float | str | None) -> float | str | None:
        if isinstance(v, float) and not (1e-6 <= v <= 1e3):
            raise ValueError(f"scale must be meters per file unit (1e-6..1000) or a unit name, got {v}")
        return v

    @field_validator("frames")
    @classmethod
    def _frame_range(cls, v: tuple[int, int] | None) -> tuple[int, int] | None:
        if v is not None and not (1 <= v[0] <= v[1] <= MAX_FRAME):
            raise ValueError(
                f"frames must be [first, last] with 1 <= first <= last <= {MAX_FRAME:,} (1-based), got {list(v)}"
            )
        return v


class CustomCamera(_Strict):
    position: tuple[float, float, float]
    lookat: tuple[float, float, float]
    fovy: float = Field(45.0, gt=1, lt=170)

    @field_validator("position", "lookat")
    @classmethod
    def _on_stage(cls, v: tuple[float, float, float]) -> tuple[float, float, float]:
        if max(map(abs, v)) > MAX_STAGE_M:
            raise ValueError(f"must be within {MAX_STAGE_M:g} m of the instructor's start, got {list(v)}")
        return v


class RenderConfig(_Strict):
    # bounds (pipeline): sizes up to 8K UHD, rates a browser plays, lengths up to an hour
    width: int = Field(1280, ge=16, le=7680, description="video width in pixels (even, 16..7680)")
    height: int = Field(720, ge=16, le=4320, description="video height in pixels (even, 16..4320)")
    fps: float = Field(DEFAULT_FPS, ge=1, le=240, description="frames per second (1..240)")
    camera: CameraPreset | CustomCamera = "staged"
    crf: int = Field(
        20,
        ge=1,
        le=51,
        description="x264 constant rate factor (lower = better; 1..51: 0 is lossless, which the "
        "browser-playable High profile does not allow)",
    )
    distance_m: float = Field(2.0, gt=0.3, le=20, description="instructor-to-robot distance (m, at most 20)")
    seconds: float | None = Field(
        None, gt=0, le=3600, description="cut every stimulus to this length (at most an hour)"
    )
    equal_length: bool = Field(
        False,
        description="loop clips shorter than `seconds` seamlessly to exactly "
        "`seconds`, so every stimulus lasts as long (the paper's configs: true)",
    )
    debug_overlay: bool = False
    # render quality (speed helper): chosen by benchmarks/bench_render.py against a 16-samples-per-pixel reference
    antialias: Antialias = Field(
        "fxaa",
        description="edge anti-aliasing: fxaa (a post filter, ~6 ms/frame at 720p; most of MSAA's "
        "steadiness on thin limbs), msaa4 (MuJoCo 4x MSAA: the steadiest edges, twice the cost of a frame on "
        "llvmpipe), none",
    )
    shadow_size: int = Field(
        1024,
        ge=256,
        le=8192,
        description="shadow map texels per side (MuJoCo "
        "<quality shadowsize>): over the +-1.8 m shadow frustum 1024 looks as 2048 does "
        "(SSIM within 0.002 of it against a 16-spp reference) for ~12 % less time per frame",
    )

    @field_validator("width", "height")
    @classmethod
    def _even(cls, v: int) -> int:
        if v % 2:
            raise ValueError(f"must be even for H.264 yuv420p, got {v}")
        return v


class GazeConfig(_Strict):
    """The gaze controller between Instant attention and Pepper's head
    (rlfd_study/engagement/gaze_controller.py); ``controller: paper`` switches it off.
    Figures: configs/study-offline.yaml, modes A and AI, 5 seeds (benchmarks/bench_gaze.py)."""

    controller: GazeController = Field(
        _GAZE.controller,
        description="natural: the largest smoothed cloud with hysteresis and a minimum fixation, "
        "minimum-jerk gaze shifts and smooth pursuit; paper: the argmax of sigma every frame sent straight "
        "to the head (only rate-limited), Algorithm 1 taken literally (its figures: the README's gaze table)",
    )
    selection: GazeSelection = Field(
        _GAZE.selection,
        description="largest_cloud: the joint whose smoothed cloud (sigma, Eq. 4) is largest, Algorithm "
        "1's own measure; tie_break_acceleration: clouds within tie_ratio of the largest count as tied and "
        "the tie goes to the joint with the largest squared second difference (joint acceleration, which "
        "the paper says its measure is not equivalent to; the former default)",
    )
    sigma_tau_s: float = Field(
        _GAZE.sigma_tau_s,
        ge=0,
        le=MAX_SETTING_S,
        description="time constant of the causal moving average of log sigma the selection compares: "
        "the paper's 'cloud evolves smoothly' holds for the expected cloud, not one Monte-Carlo draw; "
        "0.5 s is the window Algorithm 1's choice is measured on (the trade-off: the README's gaze section)",
    )
    surprise_tau_s: float = Field(
        _GAZE.surprise_tau_s,
        ge=0,
        le=MAX_SETTING_S,
        description="selection: tie_break_acceleration only: time constant of the moving average of each "
        "joint's squared second difference that breaks ties",
    )
    tie_ratio: float = Field(
        _GAZE.tie_ratio,
        ge=1,
        le=100,
        description="selection: tie_break_acceleration only: clouds within this factor of the largest "
        "count as tied; 1 = no ties",
    )
    switch_ratio: float = Field(
        _GAZE.switch_ratio,
        ge=1,
        le=100,
        description="hysteresis: a rival takes the attention only when its smoothed cloud exceeds the "
        "attended joint's by this factor (1 = whenever it is larger; larger: fewer, longer fixations "
        "further from the clouds; the trade-off: the README's gaze section)",
    )
    surprise_ratio: float = Field(
        _GAZE.surprise_ratio,
        ge=1,
        le=100,
        description="selection: tie_break_acceleration only: the attended joint keeps the attention "
        "among tied clouds while no tied rival departs this many times more from the constant-velocity "
        "prediction",
    )
    min_fixation_s: float = Field(
        _GAZE.min_fixation_s,
        ge=0,
        le=MAX_SETTING_S,
        description="minimum fixation before the next gaze shift: human fixations while "
        "watching an action last about 200-600 ms (Land & Hayhoe 2001; Flanagan & Johansson 2003)",
    )
    return_fixation_s: float = Field(
        _GAZE.return_fixation_s,
        ge=0,
        le=MAX_SETTING_S,
        description="selection: largest_cloud: a shift back to the joint just left may come after this "
        "long instead of min_fixation_s (at most min_fixation_s): when the clouds take a shift back at once "
        "the head follows them (the trade-off: the README's gaze section)",
    )
    saccade_base_s: float = Field(
        _GAZE.saccade_base_s,
        gt=0,
        le=MAX_SETTING_S,
        description="gaze-shift duration at zero amplitude (head main sequence; "
        "head gaze shifts of 20-60 deg take ~200-400 ms, Freedman & Sparks 1997)",
    )
    saccade_s_per_deg: float = Field(
        _GAZE.saccade_s_per_deg,
        ge=0,
        le=1,
        description="gaze-shift duration per degree of amplitude (30 deg: 0.22 s, minimum-jerk "
        "peak ~250 deg/s)",
    )
    speed_fraction: float = Field(
        _GAZE.speed_fraction,
        gt=0,
        le=1,
        description="a gaze shift is lengthened until its peak speed stays within this "
        "fraction of Pepper's head velocity limits (HeadYaw 7.34, HeadPitch 9.23 rad/s)",
    )
    pursuit_tau_s: float = Field(
        _GAZE.pursuit_tau_s,
        ge=0,
        le=MAX_SETTING_S,
        description="smooth-pursuit lag behind the attended joint (pursuit latency ~100 ms, "
        "Lisberger et al. 1987)",
    )
    pursuit_speed_dps: float = Field(
        _GAZE.pursuit_speed_dps,
        gt=0,
        le=10_000,
        description="top smooth-pursuit speed, deg/s (human pursuit saturates near 100 deg/s); "
        "faster joints are caught with catch-up shifts",
    )
    catchup_deg: float = Field(
        _GAZE.catchup_deg,
        gt=0,
        le=360,
        description="pursuit error that triggers a catch-up gaze shift to the same joint "
        "(a few degrees, de Brouwer et al. 2002)",
    )
    counter_rotation_fraction: float = Field(
        _GAZE.counter_rotation_fraction,
        gt=0,
        le=1,
        description="AI: the head counter-rotates the imitated torso's motion (like the "
        "vestibulo-ocular reflex) at most at this fraction of its velocity limits; 0.5 keeps the head off its "
        "limits (<= 1 % of frames) even in the bent-over swimming pose, where exact compensation would ask "
        "for 800 deg/s, and cuts the gaze miss of the attended joint from 13-16 to 3-4 deg (median)",
    )
    predict_s: float = Field(
        _GAZE.predict_s,
        ge=0,
        le=MAX_SETTING_S,
        description="a catch-up shift aims where the joint will be this far ahead at its current "
        "angular velocity (human catch-up saccades compensate target motion, de Brouwer et al. 2002); "
        "0.15 s keeps the head within ~6 deg of a 150 deg/s joint (longer horizons overshoot oscillations)",
    )


#: what ``engagement.preset: paper`` makes literal (every deviation of the default, docs/DEVIATIONS.md);
#: particles: the paper leaves M open, 2000 = the default's particle budget per joint in one filter
PAPER_PRESET: dict[str, object] = {
    "draws": ONE_FILTER.draws,
    "particles": ONE_FILTER.particles,
    "imitation_torso_reference": "world",
    "imitation_elbow_yaw_hold": False,
    "imitation_body_clearance": False,
    "n_mode_head": "still",
}
PAPER_GAZE: dict[str, object] = {"controller": "paper"}
#: keys the paper preset leaves to the user (not deviations: the paper does not fix M)
_PRESET_FREE = {"particles"}


class EngagementConfig(_Strict):
    preset: EngagementPreset = Field(
        _ENGAGEMENT.preset,
        description="natural: the study's defaults (each deviation from the paper listed in "
        "docs/DEVIATIONS.md); paper: every deviation literal at once (one filter per joint, the raw "
        "argmax of sigma sent to the head, the trunk against the world, ElbowYaw not held, the arms free "
        "to pass through the body, the N-mode head still). A key set beside preset: paper that contradicts it is an error; particles may be set",
    )
    particles: int = Field(
        _FILTER.particles,
        ge=1,
        le=100_000,
        description="particles per filter (1..100000; the cost grows linearly with particles x draws); "
        "the paper leaves M open",
    )
    draws: int = Field(
        _FILTER.draws,
        ge=1,
        le=256,
        description="independent filters per tracked joint, log sigma averaged (1 = Algorithm 1's one "
        "filter): independent draws make seeds agree on the attended limb far more than one filter of "
        "as many particles, at about its cost (the trade-off: the README's gaze section)",
    )
    alpha: float = Field(
        _FILTER.alpha, ge=1e-6, le=10, description="Eq. 4's scale of the cloud size (1e-6..10)"
    )
    sigma_init: float = Field(
        _FILTER.sigma_init, ge=1e-6, le=1e4, description="every cloud's size on frame 0 (1e-6..1e4)"
    )
    length_unit: LengthUnit = Field(
        _FILTER.length_unit,
        description="length unit inside the particle filters: with the paper's constants only "
        "cm separates unpredictable from predictable motion on real clips (see attention.py)",
    )
    noise: Noise = Field(
        _FILTER.noise,
        description="how sigma enters N(0, sigma I): as the variance (the paper's "
        "covariance sigma I) or as the standard deviation",
    )
    measure: Measure = Field(
        _FILTER.measure,
        description="when Eq. 4 measures sigma: over the resampled cloud "
        "(Algorithm 1, line 14) or over the predicted cloud before resampling",
    )
    imitation_method: ImitationMethod = _IMITATION.method
    imitation_style: ImitationStyle = _IMITATION.style
    imitation_torso_reference: TorsoReference = Field(
        _IMITATION.torso_reference,
        description="what the imitated trunk (HipRoll/HipPitch) is measured against: clip (default, the "
        "same for every skill) = the performer's mean torso posture over the clip, so Pepper shows the "
        "torso's changes (hips at their limits: boxing 2 %, breast stroke 0 %, swimming 0 %, pitch 0 % of "
        "frames); world = the pelvis heading, as Algorithm 2 states it (3 %, 98 %, 98 %, 0 %: a lying "
        "performer pins the hips); auto = clip only where the median frame's world trunk angle is outside "
        "Pepper's hip range (a different reference per skill of one study)",
    )
    imitation_elbow_yaw_hold: bool = Field(
        _IMITATION.elbow_yaw_hold,
        description="hold ElbowYaw as the elbow straightens (weight min(1, sin|ElbowRoll| / sin 25 deg)): "
        "with a straight elbow ElbowYaw is undefined and flicks the forearm; false = ElbowYaw as Algorithm 2 "
        "states it",
    )
    imitation_body_clearance: bool = Field(
        _IMITATION.body_clearance,
        description="keep the imitated arms out of the robot's own body: an arm whose geoms would sink "
        "into the torso, tablet or legs (its MJCF) is rolled outward at the shoulder by the smallest "
        "extra roll that clears it, rising and falling smoothly within the joint and velocity limits "
        "(QA's arm_in_body: boxing 62 -> 0.2 % of frames, fidelity r 0.87 -> 0.85); false = Algorithm 2's angles as they come",
    )
    n_mode_head: NModeHead = Field(
        _ENGAGEMENT.n_mode_head,
        description="N mode: still = the head turns to the demonstrator's face of the first frame and "
        "holds there (the paper: the robot 'remains stationary without any body movements', its gaze 'is "
        "not affected by the demonstrator's body movements'); face = it tracks the face (16-32 deg of yaw "
        "at 11-22 deg/s on the study clips)",
    )
    correspondence: str | None = Field(
        cast("str | None", _IMITATION.correspondence),  # None: the robot's own
        description="default: the robot's own, e.g. rlfd_study/data/robots/pepper/correspondence.yaml",
    )
    gaze: GazeConfig = Field(
        default_factory=GazeConfig,
        description="what the head does with the attention "
        "(gaze controller; controller: paper = Algorithm 1 literally)",
    )

    _paths = field_validator("correspondence")(_checked_path)

    @model_validator(mode="after")
    def _preset_consistent(self) -> EngagementConfig:
        """preset: paper beside a key that contradicts it is an error (a replication must
        not be half literal without saying so)."""
        if self.preset != "paper":
            return self
        clash = [
            f"{k}: {getattr(self, k)!r}"
            for k, v in PAPER_PRESET.items()
            if k in self.model_fields_set and k not in _PRESET_FREE and getattr(self, k) != v
        ]
        clash += [
            f"gaze.{k}: {getattr(self.gaze, k)!r}"
            for k, v in PAPER_GAZE.items()
            if k in self.gaze.model_fields_set and getattr(self.gaze, k) != v
        ]
        if clash:
            raise ValueError(
                f"preset: paper makes every deviation literal; remove {', '.join(clash)} "
                "(or use preset: natural)"
            )
        return self

    def with_preset(self, preset: str) -> EngagementConfig:
        """The effective settings under ``preset`` (``trace --preset``): paper expanded; natural
        from a paper config puts the preset's keys back to their defaults."""
        if preset == "paper" or self.preset == "natural":
            return self.model_copy(update={"preset": preset}).effective()
        fields, gaze_fields = type(self).model_fields, GazeConfig.model_fields
        update = {k: fields[k].default for k in PAPER_PRESET}
        gaze = self.gaze.model_copy(update={k: gaze_fields[k].default for k in PAPER_GAZE})
        return self.model_copy(update={**update, "preset": "natural", "gaze": gaze})

    def effective(self) -> EngagementConfig:
        """The settings the engagement code runs: these, with ``preset: paper`` expanded
        (:data:`PAPER_PRESET`, :data:`PAPER_GAZE`; particles as set, else 2000). The one
        place a preset is turned into settings; idempotent."""
        if self.preset != "paper":
            return self
        update = {k: v for k, v in PAPER_PRESET.items() if k not in (_PRESET_FREE & self.model_fields_set)}
        gaze = self.gaze.model_copy(update=PAPER_GAZE)
        return self.model_copy(update={**update, "gaze": gaze})


class PilotConfig(_Strict):
    mode: Mode = "I"
    skills: list[str] = Field(default_factory=lambda: ["boxing"])
    delays: list[float] = Field(
        default_factory=lambda: [0.5, 1.0, 2.0],
        description="imitation delays in seconds (each 0..60, whole frames)",
    )
    participants: int = Field(30, ge=1, le=100_000)


class MainConfig(_Strict):
    modes: list[Mode] = Field(default_factory=lambda: list(MODES))
    skills: list[str] = Field(default_factory=lambda: ["boxing", "rowing", "swimming", "frisbee"])
    delay: float | FromPilot = Field(
        DEFAULT_MAIN_DELAY_S,
        description="imitation delay in seconds (0..60, whole frames), or from_pilot: the pilot delay whose "
        "learning rating (the first pilot item) is highest and above every other delay by the Bonferroni post "
        "hoc tests (p_bonf < .05), read from pilot_analysis; without a clear winner the commands stop with "
        "the figures and ask for a number here",
    )
    pilot_analysis: str | None = Field(
        None,
        description="main.delay: from_pilot: the folder of the pilot's analysis (analyze --phase pilot "
        "--out DIR: its descriptives.csv and posthoc.csv); default <output.dir>/analysis/pilot (analyze's "
        "own default, <output.dir>/analysis, is where the main analysis goes); relative to the study file",
    )
    participants: int = Field(48, ge=1, le=100_000)

    @field_validator("delay", mode="before")
    @classmethod
    def _delay(cls, v: object) -> object:
        """One message for a delay that is neither 0..60 s nor from_pilot."""
        if v == FROM_PILOT:
            return v
        try:
            seconds = float(v)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise ValueError(f"expected seconds (0..60) or {FROM_PILOT}, got {v!r}") from None
        if not math.isfinite(seconds):  # as every other number of the schema says it
            raise ValueError(f"Input should be a finite number (got {v!r})")
        if isinstance(v, bool):
            raise ValueError(f"expected seconds (0..60) or {FROM_PILOT}, got {v!r}")
        if seconds < 0:
            raise ValueError(f"Input should be greater than or equal to 0 (seconds, or {FROM_PILOT})")
        if seconds > 60:
            raise ValueError(f"Input should be less than or equal to 60 (seconds, or {FROM_PILOT})")
        return seconds


class SurveyItem(_Strict):
    id: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    text: str
    kind: ItemKind = "likert"
    low: str = "Strongly disagree"
    high: str = "Strongly agree"
    min_chars: int | None = Field(
        None, ge=0, le=MAX_CHARS, description="text items: override survey.min_reason_chars"
    )
    measure: bool = Field(True, description="likert items: analysed as a dependent variable")
    check: Cue | None = Field(None, description="a manipulation check: which cue it asks about")


def _default_main_items() -> list[SurveyItem]:
    return [
        SurveyItem(id="engagement", text="The robot was engaged in learning from the instructor."),
        SurveyItem(id="acceptability", text="The robot's behaviour while learning was acceptable to me."),
        SurveyItem(id="capability", text="The robot is capable of learning the demonstrated skill."),
        SurveyItem(
            id="capability_reason",
            kind="text",
            text="Please explain your answer about the robot's learning capability.",
        ),
        SurveyItem(id="expectation", text="The robot will master the demonstrated skill."),
        SurveyItem(
            id="expectation_reason",
            kind="text",
            text="Please explain your answer about whether the robot will master the skill.",
        ),
        SurveyItem(
            id="appropriateness", text="The instructor's demonstration was appropriate for this robot."
        ),
        SurveyItem(
            id="attention_check",
            text="The robot was paying attention to the instructor's movements.",
            check="attention",
        ),
        SurveyItem(
            id="imitation_check",
            text="The robot was imitating the instructor's movements.",
            check="imitation",
        ),
    ]


def _default_pilot_items() -> list[SurveyItem]:
    return [
        SurveyItem(id="learning", text="The robot in the video is actually learning from the instructor.")
    ]


class ScreeningItem(_Strict):
    """A yes/no eligibility question asked before the sessions; a participant whose answer is
    not ``eligible`` is excluded by ``analyze`` with ``criterion`` as the reason."""

    id: str = Field(pattern=r"^[a-z][a-z0-9_]*$", description="answer field screen_<id>")
    text: str
    phases: list[Phase] = Field(description="the phases whose HIT asks it")
    eligible: YesNo = Field("no", description="the answer that lets a participant take part")
    criterion: str = Field(description="the recruitment criterion in words (the exclusion reason)")


def _default_screening() -> list[ScreeningItem]:
    # The paper's two recruitment criteria (Sections 4.2 and 4.3.2).
    return [
        ScreeningItem(
            id="robot_experience",
            phases=["pilot"],
            text="Have you ever interacted with a physical robot or a virtual robot (for example a "
            "social robot, or a robot in a simulation or a game)?",
            criterion="the pilot recruits participants with no prior experience with physical or virtual robots",
        ),
        ScreeningItem(
            id="taught_robot",
            phases=["main"],
            text="Have you ever taught a robot, for example by demonstrating movements to it or programming it?",
            criterion="the main study recruits participants with no prior experience of teaching robots",
        ),
        ScreeningItem(
            id="took_pilot",
            phases=["main"],
            text="Have you already taken part in an earlier study of ours in which you rated videos of "
            "a robot imitating a coach's movements?",
            criterion="the main study recruits participants who did not take part in the preliminary study",
        ),
    ]


#: the survey's smallest video width (px) by default: Pepper's head >= 40 px (see min_video_width_px)
MIN_VIDEO_WIDTH_PX = 680


#: the slot of ``survey.background`` filled with the design's robots: "a team of four robots"
TEAM_SLOT = "{team}"
_NUMBER_WORDS = (
    "one",
    "two",
    "three",
    "four",
    "five",
    "six",
    "seven",
    "eight",
    "nine",
    "ten",
    "eleven",
    "twelve",
)


def team_words(robots: int) -> str:
    """``a team of four robots`` (one robot per skill of the design); ``a robot`` for one."""
    if robots <= 1:
        return "a robot"
    number = _NUMBER_WORDS[robots - 1] if robots <= len(_NUMBER_WORDS) else str(robots)
    return f"a team of {number} robots"


class SurveyConfig(_Strict):
    title: str = "Watch a robot learn sports skills from a coach"
    background: str = Field(
        "Imagine you manage {team} preparing for an Olympic game. A professional "
        "coach demonstrates a sports skill to each robot. Watch each video of a coaching session, "
        "then tell us how you judge the robot's learning.",
        description="the story above the videos; {team} is replaced by the design's robots, one per "
        "skill, in words (a team of four robots; a robot)",
    )
    min_reason_chars: int = Field(15, ge=0, le=MAX_CHARS)
    reward_usd: float = Field(1.0, ge=0, le=10_000)
    demographics: bool = True
    main_items: list[SurveyItem] = Field(default_factory=_default_main_items)
    pilot_items: list[SurveyItem] = Field(default_factory=_default_pilot_items)
    instructor_first: bool = Field(
        True,
        description="each session plays the instructor-alone clip first, then the robot video "
        "(the paper says so for the main study, Section 4.3.2: participants watched the instructor's "
        "movements first; not for the pilot, which gets it too); false: no instructor clips are rendered "
        "and the sessions show the robot video only",
    )
    min_video_width_px: int = Field(
        MIN_VIDEO_WIDTH_PX,
        ge=0,
        le=3840,
        description="the survey's device check: below this displayed video width the page asks for a "
        "computer and takes no answers. Why: the attention cue is where Pepper's head points, and its head is "
        "76 px tall in a 1280 px staged frame (5.9 % of the width): about 20 px in a phone's 390 px layout, "
        "40 px at 680 px (the desktop layout shows the video about 760 px wide). 0 turns the check off",
    )
    screening: list[ScreeningItem] = Field(
        default_factory=_default_screening,
        description="eligibility questions (default: the paper's recruitment criteria); [] asks none",
    )

    def screening_items(self, phase: str) -> list[ScreeningItem]:
        """The screening questions the phase's HIT asks."""
        return [s for s in self.screening if phase in s.phases]

    def min_chars(self, item: SurveyItem) -> int:
        """Characters a free-text reason needs (after trimming): the item's own, else the survey's."""
        return self.min_reason_chars if item.min_chars is None else item.min_chars


class QCConfig(_Strict):
    straight_lining: bool = True
    min_reason_chars: int | None = Field(
        None, ge=0, le=MAX_CHARS, description="default: survey.min_reason_chars"
    )
    duplicate_workers: bool = True
    rejected_assignments: bool = True
    manipulation_checks: bool = False
    manipulation_threshold: float = Field(
        4.0,
        ge=1,
        le=LIKERT_POINTS,
        description=f"cued modes must rate the check above this (on the 1..{LIKERT_POINTS} scale)",
    )
    screening: bool = Field(
        True,
        description="exclude participants whose screening answer fails a "
        "criterion of survey.screening (the paper's recruitment criteria)",
    )
    duplicate_participants: bool = Field(
        True,
        description="a participant id (one counterbalanced sequence) answered by several workers "
        "counts once: the first submission that passes every other rule is kept",
    )
    min_age: int = Field(
        18, ge=0, le=150, description="ages outside [min_age, max_age] are flagged in the report"
    )
    max_age: int = Field(100, ge=1, le=150, description="see min_age")


class MocapConfig(_Strict):
    catalog: str | None = Field(
        None,
        description="clip catalog YAML, relative to the study file (default: the "
        "bundled catalog of the paper's CMU trials, rlfd_study/data/mocap/catalog.yaml)",
    )
    dir: str = "mocap"
    allow_outside_dir: bool = Field(
        False,
        description="allow skills' file:/asf: paths outside mocap.dir (refused by "
        "default: a path like ../../x is almost always a mistake)",
    )

    _paths = field_validator("catalog", "dir")(_checked_path)


class OutputConfig(_Strict):
    dir: str = "out"
    stimuli_base_url: str = Field(
        "https://example.org/stimuli/",
        description="where videos/ is hosted: a folder URL the file name is "
        "appended to, or a template that holds {name} (the file name with its suffix, so a video and its "
        "poster get different URLs; {id} may appear beside it), e.g. https://host/s/{name}?sig=... for signed "
        "URLs (rlfd_study.study.urls)",
    )

    _paths = field_validator("dir")(_checked_path)

    @field_validator("stimuli_base_url")
    @classmethod
    def _url(cls, v: str) -> str:
        from rlfd_study.study.urls import is_template, url_problem

        problem = url_problem(v)
        if problem:
            raise ValueError(f"{problem}, got {v!r}")
        return v if is_template(v) or v.endswith("/") else v + "/"


#: where Prolific takes a participant back after the task (``?cc=<completion code>`` is appended)
PROLIFIC_COMPLETION_URL = "https://app.prolific.com/submissions/complete"


class ProlificConfig(_Strict):
    """``platform: prolific``: Prolific recruits, a Turkle server the lab hosts runs the survey."""

    completion_code: str | None = Field(
        None,
        pattern=r"^[A-Za-z0-9]{1,64}$",
        description="the study's completion code on Prolific (Study > Completion paths); the page sends "
        "each participant to the completion URL with it after a successful submission (required to publish)",
    )
    turkle_url: str | None = Field(
        None,
        description="the base URL of the lab's Turkle server (e.g. https://turkle.lab.example.org), which "
        "publish and collect talk to through its REST API and participants open (required to publish)",
    )
    completion_url: str = Field(
        PROLIFIC_COMPLETION_URL,
        description="Prolific's completion URL, ?cc=<completion_code> appended (another address only for a "
        "local stand-in in tests)",
    )
    session_minutes: float = Field(
        1.5,
        gt=0,
        le=600,
        description="minutes a participant needs to answer one session's questions, added to the "
        "videos' length for the estimated completion time publish writes",
    )

    @field_validator("turkle_url", "completion_url")
    @classmethod
    def _http(cls, v: str | None) -> str | None:
        if v is None:
            return v
        if not re.match(r"^https?://[^\s/?#]+", v):
            raise ValueError(f"expected an http(s) URL, got {v!r}")
        return v.rstrip("/")


class StudyConfig(_Strict):
    name: str
    seed: int = Field(
        DEFAULT_SEED, ge=0, le=2**32 - 1, description="the study seed (0..2^32-1, numpy's range)"
    )
    robot: str = Field(
        "pepper",
        description="the robot that watches the instructor: a name in the robot registry "
        "(rlfd_study.robot.registry.ROBOTS; bundled: pepper, SoftBank's 1.2 m Pepper, and nao, "
        "SoftBank's 0.58 m NAO, staged on a table), or the path of a robot folder (relative to "
        "the study file: its MJCF or URDF, robot.yaml and correspondence.yaml; docs/ROBOTS.md)",
    )
    mocap: MocapConfig = MocapConfig()
    skills: dict[str, SkillConfig]
    render: RenderConfig = RenderConfig()
    engagement: EngagementConfig = EngagementConfig()
    pilot: PilotConfig | None = PilotConfig()
    main: MainConfig | None = MainConfig()
    output: OutputConfig = OutputConfig()
    survey: SurveyConfig = SurveyConfig()
    qc: QCConfig = QCConfig()
    platform: PlatformName = Field(
        "mturk",
        description="the recruiting platform the study runs on: its task files, per-participant "
        "files, results export and worker files (rlfd_study.platforms registers the names)",
    )
    prolific: ProlificConfig = ProlificConfig()
    #: directory of the YAML file (set by load_study; relative paths resolve against it)
    base_dir: str = Field(".", exclude=True)
    _lines: LineMap | None = PrivateAttr(None)
    _source: str | None = PrivateAttr(None)
    _defaulted: tuple[str, ...] = PrivateAttr(())  # the phases the YAML leaves out (the paper's assumed)

    @field_validator("robot")
    @classmethod
    def _registered_robot(cls, name: str) -> str:
        from rlfd_study.robot.registry import ROBOTS, is_robot_folder

        if name not in ROBOTS and not is_robot_folder(name):
            raise ValueError(
                f"unknown robot {name!r}; expected one of {', '.join(ROBOTS)}, or the path of a "
                "robot folder (with a '/', e.g. ./my_robot)"
            )
        return name

    def robot_ref(self) -> str:
        """What :func:`rlfd_study.robot.registry.load_robot` takes: the registered name, or a
        robot folder's path made absolute against the study file."""
        from rlfd_study.robot.registry import is_robot_folder

        return str(self.resolve(self.robot)) if is_robot_folder(self.robot) else self.robot

    def defaulted_phases(self) -> tuple[str, ...]:
        """The phases (``pilot``, ``main``) the YAML does not mention: the paper's are assumed."""
        return self._defaulted

    def design_skills(self) -> list[str]:
        """The skills the design's phases show, in first-seen order."""
        phases = [p for p in (self.pilot, self.main) if p is not None]
        return list(dict.fromkeys(skill for p in phases for skill in p.skills))

    def survey_background(self) -> str:
        """``survey.background`` with :data:`TEAM_SLOT` filled from the design's skills."""
        return self.survey.background.replace(TEAM_SLOT, team_words(len(self.design_skills())))

    def resolve(self, path: str | os.PathLike[str]) -> Path:
        """A config path made absolute against the YAML file's directory."""
        p = Path(os.path.expanduser(str(path)))
        return Path(os.path.normpath(p if p.is_absolute() else Path(self.base_dir) / p))

    def mocap_dir(self) -> Path:
        """Where clips are looked up: ``$RLFD_MOCAP_DIR`` if set, else ``mocap.dir``."""
        env = os.environ.get("RLFD_MOCAP_DIR")
        return Path(os.path.expanduser(env)) if env else self.resolve(self.mocap.dir)

    def engagement_resolved(self) -> EngagementConfig:
        """``engagement`` with its preset expanded (:meth:`EngagementConfig.effective`) and a
        configured correspondence path made absolute against the study file, so rendering,
        tracing and the inputs hash all read the same settings."""
        eng = self.engagement.effective()
        if eng.correspondence:
            eng = eng.model_copy(update={"correspondence": str(self.resolve(eng.correspondence))})
        return eng

    def mocap_dirs(self) -> list[Path]:
        """The clip search path: :meth:`mocap_dir` first; with ``$RLFD_MOCAP_DIR`` set, the
        study's own ``mocap.dir`` next (a clip kept beside the study still resolves while the
        variable points at a shared clip folder); last the package's bundled motion
        (``rlfd_study/data/mocap``, e.g. ``demo_wave.bvh``), so pointing ``RLFD_MOCAP_DIR``
        at the CMU clips never hides the bundled demo."""
        from rlfd_study.data import MOCAP_DIR as bundled

        dirs: list[Path] = []
        for d in (self.mocap_dir(), self.resolve(self.mocap.dir), bundled):
            if d.is_dir() or not dirs:  # the first stays even when missing: errors name it
                if all(d.resolve() != seen.resolve() for seen in dirs):
                    dirs.append(d)
        return dirs

    def items(self, phase: str) -> list[SurveyItem]:
        return list(self.survey.pilot_items if phase == "pilot" else self.survey.main_items)

    @property
    def source(self) -> str | None:
        """The YAML file this config came from (None when built in code)."""
        return self._source

    def where(self, *loc: str | int) -> dict:
        """``file``/``line``/``field`` keyword arguments for an :class:`InputError` about ``loc``."""
        line = self._lines.line(loc) if self._lines is not None else None
        return {"file": self._source, "line": line, "field": _dotted(loc)}

    def problem(self, message: str, *loc: str | int) -> Problem:
        return Problem(message, **self.where(*loc))


#: CMU ASF bone names: how configs name tracked joints, whatever the clip's file format.
CMU_BONES: frozenset[str] = frozenset(_CMU_BONE_ORDER)


def _whole_frames(seconds: float, fps: float) -> bool:
    if not math.isfinite(seconds * fps):
        return False
    return abs(seconds * fps - round(seconds * fps)) < 1e-6


def _frame_hint(seconds: float, fps: float) -> str:
    lo = int(seconds * fps) / fps
    hi = (int(seconds * fps) + 1) / fps
    return (
        f"{seconds:g} s is {seconds * fps:.4g} frames at {fps:g} fps; the delay buffer holds whole "
        f"frames: use a multiple of 1/{fps:g} s (e.g. {lo:.4g} or {hi:.4g})"
    )


def _section(model: type[BaseModel], data: dict, key: str, default):
    """A section validated alone (None when invalid: its errors are reported already)."""
    if key not in data:
        return default
    try:
        return model.model_validate(data[key]) if data[key] is not None else None
    except Exception:  # pydantic errors come from the whole-model pass
        return "invalid"


def _cross_problems(data: dict, where) -> list[Problem]:
    """The checks between sections that need no file, on each section that validated."""
    render = _section(RenderConfig, data, "render", RenderConfig())
    pilot = _section(PilotConfig, data, "pilot", PilotConfig())
    main = _section(MainConfig, data, "main", MainConfig())
    raw_skills = data.get("skills")
    skill_names = set(map(str, raw_skills)) if isinstance(raw_skills, dict) else None
    fps = _render_fps(render, data)
    problems: list[Problem] = []
    for phase, sec in (("pilot", pilot), ("main", main)):
        if isinstance(sec, (PilotConfig, MainConfig)):
            problems += _phase_skill_problems(data, phase, sec, skill_names, where)
    if isinstance(pilot, PilotConfig):
        problems += _pilot_delay_problems(pilot, fps, where)
    if isinstance(main, MainConfig):
        problems += _main_problems(main, fps, where)
    if isinstance(raw_skills, dict):
        problems += _tracked_problems(raw_skills, where)
    if isinstance(render, RenderConfig) and render.seconds is not None and render.seconds * render.fps < 1:
        problems.append(
            Problem(
                f"{render.seconds:g} s is less than one frame at {render.fps:g} fps; a stimulus needs at "
                f"least 1/{render.fps:g} s",
                **where("render", "seconds"),
            )
        )
    problems += _survey_item_problems(data, pilot, main, where)
    qc = _section(QCConfig, data, "qc", QCConfig())
    if isinstance(qc, QCConfig) and qc.min_age > qc.max_age:
        problems.append(
            Problem(
                f"{qc.min_age} is above qc.max_age ({qc.max_age}): no age could pass",
                **where("qc", "min_age"),
            )
        )
    survey = data.get("survey")
    if isinstance(survey, dict):
        for key in ("main_items", "pilot_items"):
            items = survey.get(key)
            if isinstance(items, list):
                problems += _dupes(
                    [it.get("id") for it in items if isinstance(it, dict)], where, "survey", key
                )
    return problems


def _survey_item_problems(data: dict, pilot, main, where) -> list[Problem]:
    """Each phase the study runs asks at least one survey item (the survey refuses none)."""
    survey = data.get("survey")
    problems: list[Problem] = []
    for phase, sec in (("pilot", pilot), ("main", main)):
        key = f"{phase}_items"
        if sec is None or not isinstance(survey, dict) or survey.get(key) != []:
            continue
        problems.append(
            Problem(
                f"expected at least one survey item: the {phase} phase asks them after each video "
                f"(or set {phase}: null to leave the phase out)",
                **where("survey", key),
            )
        )
    return problems


def _render_fps(render, data: dict) -> float | None:
    """The render rate, also read from a render section that has other errors (else None)."""
    fps = render.fps if isinstance(render, RenderConfig) else None
    if fps is None and isinstance(data.get("render"), dict):  # the render section has other errors
        raw_fps = data["render"].get("fps", 30.0)
        fps = float(raw_fps) if isinstance(raw_fps, (int, float)) and 0 < raw_fps < math.inf else None
    return fps


def _dupes(values: list, where, *loc) -> list[Problem]:
    """A problem for each value listed a second time."""
    problems, seen = [], set()
    for i, v in enumerate(values):
        key = repr(v)  # a list or mapping in the list is hashable as its text (the schema refuses it)
        if key in seen:
            problems.append(Problem(f"{v!r} is listed twice", **where(*loc, i)))
        seen.add(key)
    return problems


def _phase_skill_problems(data: dict, phase: str, sec, skill_names: set[str] | None, where) -> list[Problem]:
    """A phase's skills: at least one, each defined in the skills section, none twice."""
    problems: list[Problem] = []
    if not sec.skills:
        problems.append(Problem("needs at least one skill", **where(phase, "skills")))
    given = isinstance(data.get(phase), dict) and "skills" in data[phase]
    for i, name in enumerate(sec.skills):
        if skill_names is not None and name not in skill_names:
            known = ", ".join(sorted(skill_names)) or "(none)"
            default = (
                ""
                if given
                else (
                    f" ({phase}.skills defaults to {list(sec.skills)}: list the "
                    f"skills to use, or set {phase}: null to leave the phase out)"
                )
            )
            hint = did_you_mean(name, skill_names)
            problems.append(
                Problem(
                    f"unknown skill {name!r}; {hint}the skills section defines: {known}{default}",
                    **where(phase, "skills", i),
                )
            )
    return problems + _dupes(sec.skills, where, phase, "skills")


def _pilot_delay_problems(pilot: PilotConfig, fps: float | None, where) -> list[Problem]:
    """The pilot's delays: at least one, none twice, each in 0-60 s and a whole number of frames."""
    problems: list[Problem] = []
    if not pilot.delays:
        problems.append(Problem("needs at least one delay", **where("pilot", "delays")))
    problems += _dupes(pilot.delays, where, "pilot", "delays")
    for i, d in enumerate(pilot.delays):
        if d < 0 or d > 60:
            problems.append(
                Problem(f"a delay must be between 0 and 60 s, got {d:g}", **where("pilot", "delays", i))
            )
        elif fps and not _whole_frames(d, fps):
            problems.append(Problem(_frame_hint(d, fps), **where("pilot", "delays", i)))
    return problems


def _main_problems(main: MainConfig, fps: float | None, where) -> list[Problem]:
    """The main phase: at least one mode, none twice, a delay of whole frames."""
    problems: list[Problem] = []
    if not main.modes:
        problems.append(Problem(f"needs at least one mode of {', '.join(MODES)}", **where("main", "modes")))
    problems += _dupes(main.modes, where, "main", "modes")
    if fps and not isinstance(main.delay, str) and not _whole_frames(main.delay, fps):
        problems.append(Problem(_frame_hint(main.delay, fps), **where("main", "delay")))
    return problems


def _tracked_problems(raw_skills: dict, where) -> list[Problem]:
    """Each skill's tracked joints: CMU ASF bone names, none twice."""
    from rlfd_study.errors import unknown_name  # did you mean the nearest name, then every name

    problems: list[Problem] = []
    for name, raw in raw_skills.items():
        tracked = raw.get("tracked") if isinstance(raw, dict) else None
        if not isinstance(tracked, list):
            continue
        problems += _dupes(tracked, where, "skills", name, "tracked")
        for i, joint in enumerate(tracked):
            if isinstance(joint, str) and joint not in CMU_BONES:
                known = sorted(CMU_BONES)
                wrong = unknown_name("joint", joint, known, where="tracked joints are CMU ASF bone names")
                problems.append(Problem(wrong.problems[0].message, **where("skills", name, "tracked", i)))
    return problems


def _parse(path: Path) -> tuple[dict, LineMap]:
    # one pass of libyaml (when present): the node tree gives the lines, the data is built
    # from it; alias bombs, deep nesting and non-UTF-8 bytes are InputErrors (yamlload)
    data, lines = load_with_lines(path, "study file")
    if not isinstance(data, dict):
        raise InputError("expected a mapping of study settings at the top level", file=path, line=1)
    return dict(data), lines


#: pydantic's error types for text given where a number is expected
_NUMBER_ERRORS = frozenset({"int_parsing", "int_parsing_size", "int_type", "float_parsing", "float_type"})


def _message(err: ErrorDetails) -> str:
    msg = pydantic_message(err)
    value = err.get("input")
    hint = number_form_hint(value)
    if hint is not None and err.get("type") in _NUMBER_ERRORS:
        return f"expected a number; {hint}"
    if hint is not None:
        msg += f"; {hint}"
    elif isinstance(value, bool) and err.get("type") == "literal_error":
        msg += f" ({str(value).lower()} is read as a boolean: quote it where text is meant)"
        return msg
    if err.get("type") not in ("missing", "extra_forbidden") and "input" in err:
        shown = repr(err["input"])
        if len(shown) <= 60 and not isinstance(err["input"], (dict, list)) and "got " not in msg:
            msg += f" (got {shown})"
    if err.get("type") == "extra_forbidden":
        hint = did_you_mean(str(err["loc"][-1]), _settings_at(tuple(err["loc"])))
        msg = f"unknown setting ({hint or 'check the spelling; '}see `rlfd-study config --schema` or docs/SETTINGS.md for every setting)"
    return msg


def _models(annotation) -> list[type[BaseModel]]:
    """The pydantic models a field can hold, through Optional, unions, lists and dict values."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    args = get_args(annotation)[1:] if get_origin(annotation) is dict else get_args(annotation)
    return [m for a in args for m in _models(a)]


def _settings_at(loc: tuple) -> list[str]:
    """The setting names allowed beside the last key of ``loc`` (for "did you mean")."""
    models: list[type[BaseModel]] = [StudyConfig]
    for part in loc[:-1]:  # a part that is no field is a dict key, list index or union member
        fields = [m.model_fields[part] for m in models if isinstance(part, str) and part in m.model_fields]
        if fields:
            models = [m for f in fields for m in _models(f.annotation)]
    return sorted({name for m in models for name in m.model_fields if name != "base_dir"})


def load_study(path: str | os.PathLike[str]) -> StudyConfig:
    """Read and validate a study YAML; every problem is reported at once with file, line
    and field (schema errors and the cross-field checks that need no file)."""
    from pydantic import ValidationError

    path = Path(path)
    data, lines = _parse(path)
    data.pop("base_dir", None)
    data["base_dir"] = str(path.resolve().parent)
    src = str(path)

    def where(*loc):
        return {"file": src, "line": lines.line(loc), "field": _dotted(loc)}

    problems = [
        Problem("this key is given twice (YAML keeps only the last)", src, line, _dotted(loc))
        for loc, line in lines.duplicates
    ]
    cfg = None
    try:
        cfg = StudyConfig.model_validate(data)
    except ValidationError as exc:
        for err in exc.errors():
            loc = tuple(err["loc"])
            problems.append(Problem(_message(err), src, lines.line(loc), _dotted(loc)))
    problems.extend(_cross_problems(data, where))
    if problems:
        problems.sort(key=lambda p: p.line or 0)
        raise InputError(problems=problems)
    assert cfg is not None
    cfg._lines = lines
    cfg._source = src
    cfg._defaulted = tuple(phase for phase in PHASES if phase not in data)
    return cfg
