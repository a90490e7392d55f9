"""The engagement layer's own settings: frozen dataclasses with the study's defaults.

The engagement code takes these and never the study's pydantic models: the study layer builds
them from its ``engagement`` section (:func:`rlfd_study.study.trajectory.engagement_settings`).
The defaults live here once; the schema's fields (:class:`rlfd_study.study.config.EngagementConfig`,
``GazeConfig``) take theirs from :data:`DEFAULT_FILTER`, :data:`DEFAULT_IMITATION` and
:data:`DEFAULT_GAZE`. No numpy or scipy here, so the schema can import it cheaply.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from rlfd_study.choices import (
    KERNELS,
    MEASURE_MODES,
    NOISE_MODES,
    EngagementPreset,
    GazeController,
    GazeSelection,
    ImitationMethod,
    ImitationStyle,
    LengthUnit,
    Measure,
    NModeHead,
    Noise,
    TorsoReference,
)
from rlfd_study.errors import InputError

#: filter length unit -> factor from metres
UNIT_SCALE: dict[str, float] = {"m": 1.0, "cm": 100.0, "mm": 1000.0}


@dataclass(frozen=True)
class FilterSettings:
    """How the filters of Algorithm 1 are set up: the ``engagement`` settings of the study
    YAML (see :mod:`rlfd_study.engagement.attention` for each choice) and which kernel runs the step.

    Checked when a :class:`~rlfd_study.engagement.attention.ParticleFilterBank` is built, so
    that a bad setting given to ``instant_attention`` is reported after the positions, as it always was."""

    particles: int = 125
    alpha: float = 0.02
    sigma_init: float = 1.0
    length_unit: LengthUnit = "cm"
    noise: Noise = "variance"
    measure: Measure = "resampled"
    kernel: str = "numba"
    draws: int = 16

    def check(self) -> None:
        """InputError for a unit, mode or kernel that does not exist, or a non-positive constant."""
        if self.length_unit not in UNIT_SCALE:
            raise InputError(
                f"length unit must be one of {', '.join(UNIT_SCALE)}, got {self.length_unit!r}",
                field="length_unit",
            )
        for name, value, allowed in (
            ("noise", self.noise, NOISE_MODES),
            ("measure", self.measure, MEASURE_MODES),
            ("kernel", self.kernel, KERNELS),
        ):
            if value not in allowed:
                raise InputError(f"{name} must be one of {allowed}, got {value!r}", field=name)
        if self.particles < 1 or self.draws < 1 or self.alpha <= 0 or self.sigma_init <= 0:
            raise InputError("particles and draws must be >= 1, alpha and sigma_init > 0", field="engagement")


#: the study's defaults: 16 independent filters of 125 particles per joint, the paper's constants,
#: centimetres, sigma as a variance, measured after resampling
DEFAULT_FILTER = FilterSettings()
#: Algorithm 1's one filter per joint (M is the paper's free choice: the same 2000 particles per joint)
ONE_FILTER = FilterSettings(particles=2000, draws=1)


@dataclass(frozen=True)
class ImitationSettings:
    """How the instructor is imitated: the ``engagement.imitation_*`` settings of the study
    YAML and its correspondence file (None: the robot's own); see
    :mod:`rlfd_study.engagement.imitation`.

    The defaults are the study's; ``imitation.LITERAL`` is Algorithm 2 as the paper states it."""

    method: ImitationMethod = "algorithm2"
    style: ImitationStyle = "anatomical"
    correspondence: str | Path | None = None
    torso_reference: TorsoReference = "clip"
    elbow_yaw_hold: bool = True
    body_clearance: bool = True


#: the study's defaults (the trunk against the clip's mean posture for every skill, ElbowYaw held,
#: the arms kept out of the robot's body)
DEFAULT_IMITATION = ImitationSettings()


@dataclass(frozen=True)
class GazeSettings:
    """The gaze controller between Instant attention and Pepper's head
    (:mod:`rlfd_study.engagement.gaze_controller`, where each step is explained; the study
    YAML's ``engagement.gaze`` describes every field); ``controller="paper"`` switches it off."""

    controller: GazeController = "natural"
    selection: GazeSelection = "largest_cloud"
    sigma_tau_s: float = 0.5
    surprise_tau_s: float = 0.4
    tie_ratio: float = 3.0
    switch_ratio: float = 1.02
    surprise_ratio: float = 1.3
    min_fixation_s: float = 0.3
    return_fixation_s: float = 0.1
    saccade_base_s: float = 0.1
    saccade_s_per_deg: float = 0.004
    speed_fraction: float = 0.8
    pursuit_tau_s: float = 0.1
    pursuit_speed_dps: float = 100.0
    catchup_deg: float = 5.0
    counter_rotation_fraction: float = 0.5
    predict_s: float = 0.15


#: the defaults (chosen from the trade-off benchmarks/bench_gaze.py prints; figures in the README)
DEFAULT_GAZE = GazeSettings()


@dataclass(frozen=True)
class EngagementSettings:
    """Everything the robot's cues depend on besides the clip: the attention filters, the
    imitation, the gaze controller and the N-mode head (``still``: on the first frame's face;
    ``face``: tracking it). ``preset`` only names the study preset these settings were
    expanded from (the study layer expands it; the trace header records it)."""

    filters: FilterSettings = DEFAULT_FILTER
    imitation: ImitationSettings = DEFAULT_IMITATION
    gaze: GazeSettings = DEFAULT_GAZE
    n_mode_head: NModeHead = "still"
    preset: EngagementPreset = "natural"


DEFAULT_ENGAGEMENT = EngagementSettings()
