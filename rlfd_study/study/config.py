"""The study YAML, validated with pydantic: the one contract between the layers.

``load_study(path)`` returns a :class:`StudyConfig` or raises :class:`InputError` listing
every problem with its file, line and field. Relative paths in the file are resolved
against the directory of the YAML file (see :func:`StudyConfig.resolve`).
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

MODES: tuple[str, ...] = ("N", "A", "I", "AI")
Mode = Literal["N", "A", "I", "AI"]
PHASES: tuple[str, ...] = ("pilot", "main")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class SkillConfig(_Strict):
    """One skill: which clip, which part of it, which joints the attention tracks."""

    clip: str | None = Field(None, description="trial id in the mocap catalog, e.g. '13_17'")
    file: str | None = Field(None, description="motion file (AMC or BVH), relative to mocap.dir")
    asf: str | None = Field(None, description="ASF skeleton for an AMC file, relative to mocap.dir")
    description: str = ""
    stand_in: str | None = Field(None, description="label shown wherever a stand-in clip is used")
    start_s: float = Field(0.0, ge=0)
    end_s: float | None = Field(None, gt=0)
    repeat: int = Field(1, ge=1)
    tracked: list[str] = Field(default_factory=list, description="joints (CMU bone names) tracked by attention")

    @model_validator(mode="after")
    def _clip_or_file(self) -> "SkillConfig":
        if not self.clip and not self.file:
            raise ValueError("a skill needs either 'clip' (a catalog trial) or 'file'")
        if self.end_s is not None and self.end_s <= self.start_s:
            raise ValueError(f"end_s ({self.end_s}) must be after start_s ({self.start_s})")
        return self


class CustomCamera(_Strict):
    position: tuple[float, float, float]
    lookat: tuple[float, float, float]
    fovy: float = Field(45.0, gt=1, lt=170)


class RenderConfig(_Strict):
    width: int = Field(1280, gt=0)
    height: int = Field(720, gt=0)
    fps: float = Field(30.0, gt=0)
    camera: Literal["staged", "side", "front", "over_shoulder"] | CustomCamera = "staged"
    crf: int = Field(20, ge=0, le=51, description="x264 constant rate factor (lower = better)")
    distance_m: float = Field(2.0, gt=0.3, description="instructor-to-robot distance")
    seconds: float | None = Field(None, gt=0, description="cut every stimulus to this length")
    debug_overlay: bool = False

    @field_validator("width", "height")
    @classmethod
    def _even(cls, v: int) -> int:
        if v % 2:
            raise ValueError(f"must be even for H.264 yuv420p, got {v}")
        return v


class EngagementConfig(_Strict):
    particles: int = Field(500, ge=1)
    alpha: float = Field(0.02, gt=0)
    sigma_init: float = Field(1.0, gt=0)
    length_unit: Literal["m", "cm", "mm"] = "cm"
    imitation_method: Literal["algorithm2", "direction"] = "algorithm2"
    imitation_style: Literal["anatomical", "mirror"] = "anatomical"
    correspondence: str | None = Field(None, description="default: the bundled robots/pepper_correspondence.yaml")


class PilotConfig(_Strict):
    mode: Mode = "I"
    skills: list[str] = Field(default_factory=lambda: ["boxing"])
    delays: list[float] = Field(default_factory=lambda: [0.5, 1.0, 2.0])
    participants: int = Field(30, ge=1)


class MainConfig(_Strict):
    modes: list[Mode] = Field(default_factory=lambda: list(MODES))
    skills: list[str] = Field(default_factory=lambda: ["boxing", "rowing", "swimming", "frisbee"])
    delay: float = Field(1.0, ge=0)
    participants: int = Field(48, ge=1)


class SurveyItem(_Strict):
    id: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    text: str
    kind: Literal["likert", "text"] = "likert"
    low: str = "Strongly disagree"
    high: str = "Strongly agree"
    min_chars: int | None = Field(None, ge=0, description="text items: override survey.min_reason_chars")
    measure: bool = Field(True, description="likert items: analysed as a dependent variable")
    check: Literal["attention", "imitation"] | None = Field(
        None, description="a manipulation check: which cue it asks about"
    )


def _default_main_items() -> list[SurveyItem]:
    return [
        SurveyItem(id="engagement", text="The robot was engaged in learning from the instructor."),
        SurveyItem(id="acceptability", text="The robot's behaviour while learning was acceptable to me."),
        SurveyItem(id="capability", text="The robot is capable of learning the demonstrated skill."),
        SurveyItem(id="capability_reason", kind="text", text="Please explain your answer about the robot's learning capability."),
        SurveyItem(id="expectation", text="The robot will master the demonstrated skill."),
        SurveyItem(id="expectation_reason", kind="text", text="Please explain your answer about whether the robot will master the skill."),
        SurveyItem(id="appropriateness", text="The instructor's demonstration was appropriate for this robot."),
        SurveyItem(id="attention_check", text="The robot was paying attention to the instructor's movements.", check="attention"),
        SurveyItem(id="imitation_check", text="The robot was imitating the instructor's movements.", check="imitation"),
    ]


def _default_pilot_items() -> list[SurveyItem]:
    return [SurveyItem(id="learning", text="The robot in the video is actually learning from the instructor.")]


class SurveyConfig(_Strict):
    title: str = "Watch a robot learn sports skills from a coach"
    background: str = (
        "Imagine you manage a team of four robots preparing for an Olympic game. A professional "
        "coach demonstrates a sports skill to each robot. Watch each video of a coaching session, "
        "then tell us how you judge the robot's learning."
    )
    min_reason_chars: int = Field(15, ge=0)
    reward_usd: float = Field(1.0, ge=0)
    demographics: bool = True
    main_items: list[SurveyItem] = Field(default_factory=_default_main_items)
    pilot_items: list[SurveyItem] = Field(default_factory=_default_pilot_items)


class QCConfig(_Strict):
    straight_lining: bool = True
    min_reason_chars: int | None = Field(None, ge=0, description="default: survey.min_reason_chars")
    duplicate_workers: bool = True
    rejected_assignments: bool = True
    manipulation_checks: bool = False
    manipulation_threshold: float = Field(4.0, description="cued modes must rate the check above this")


class MocapConfig(_Strict):
    catalog: str = "mocap/catalog.yaml"
    dir: str = "mocap"


class OutputConfig(_Strict):
    dir: str = "out"
    stimuli_base_url: str = "https://example.org/stimuli/"

    @field_validator("stimuli_base_url")
    @classmethod
    def _url(cls, v: str) -> str:
        from urllib.parse import urlparse

        parsed = urlparse(v)
        if parsed.scheme not in ("http", "https") or not parsed.netloc:
            raise ValueError(f"expected an http(s) URL such as https://example.org/stimuli/, got {v!r}")
        return v if v.endswith("/") else v + "/"


class StudyConfig(_Strict):
    name: str
    seed: int = 0
    mocap: MocapConfig = MocapConfig()
    skills: dict[str, SkillConfig]
    render: RenderConfig = RenderConfig()
    engagement: EngagementConfig = EngagementConfig()
    pilot: PilotConfig | None = PilotConfig()
    main: MainConfig | None = MainConfig()
    output: OutputConfig = OutputConfig()
    survey: SurveyConfig = SurveyConfig()
    qc: QCConfig = QCConfig()
    #: directory of the YAML file (set by load_study; relative paths resolve against it)
    base_dir: str = Field(".", exclude=True)

    def resolve(self, path: str | os.PathLike[str]) -> Path:
        """A config path made absolute against the YAML file's directory."""
        p = Path(os.path.expanduser(str(path)))
        return p if p.is_absolute() else Path(self.base_dir) / p

    def mocap_dir(self) -> Path:
        """Where clips are looked up: ``$RLFD_MOCAP_DIR`` if set, else ``mocap.dir``."""
        env = os.environ.get("RLFD_MOCAP_DIR")
        return Path(env) if env else self.resolve(self.mocap.dir)

    def items(self, phase: str) -> list[SurveyItem]:
        return list(self.survey.pilot_items if phase == "pilot" else self.survey.main_items)


def load_study(path: str | os.PathLike[str]) -> StudyConfig:
    """Read and validate a study YAML; every problem is reported with file and field.

    (Line numbers for each problem: see the YAML line map in this module.)
    """
    import yaml
    from pydantic import ValidationError

    from rlfd_study.errors import InputError, Problem

    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read the study file: {exc.strerror}", file=path) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise InputError(
            f"not valid YAML: {getattr(exc, 'problem', exc)}", file=path,
            line=None if mark is None else mark.line + 1,
        ) from None
    if not isinstance(data, dict):
        raise InputError("expected a mapping of study settings at the top level", file=path, line=1)
    data = dict(data)
    data["base_dir"] = str(path.resolve().parent)
    try:
        return StudyConfig.model_validate(data)
    except ValidationError as exc:
        problems = [
            Problem(err["msg"], str(path), None, ".".join(str(p) for p in err["loc"]))
            for err in exc.errors()
        ]
        raise InputError(problems=problems) from None
