"""The fixed choice sets of the study's settings, each written once: a leaf every layer may
import. The YAML schema (:mod:`rlfd_study.study.config`), the CLI options (typer choices) and
the layers that check a setting (engagement, render) all name these."""

from __future__ import annotations

from typing import Literal, get_args

Mode = Literal["N", "A", "I", "AI"]
MODES: tuple[Mode, ...] = get_args(Mode)
#: which letter of a mode name shows the cue a check item asks about (A and AI show attention)
CUE_LETTER: dict[str, str] = {"attention": "A", "imitation": "I"}
Cue = Literal["attention", "imitation"]
Phase = Literal["pilot", "main"]
PHASES: tuple[str, ...] = get_args(Phase)
#: ``main.delay: from_pilot``: the main study's delay is the pilot's best (study/pilot_delay.py)
FromPilot = Literal["from_pilot"]
FROM_PILOT: str = get_args(FromPilot)[0]

# render
CameraPreset = Literal["staged", "side", "front", "over_shoulder"]
Antialias = Literal["fxaa", "msaa4", "none"]
ANTIALIAS_CHOICES: tuple[str, ...] = get_args(Antialias)
SupportChoice = Literal["auto", "none"]

# mocap (BVH helper)
UpAxis = Literal["y", "z"]
ScaleUnit = Literal["m", "dm", "cm", "mm", "in", "cmu"]

# engagement: Instant attention (Algorithm 1)
LengthUnit = Literal["m", "cm", "mm"]
LENGTH_UNITS: tuple[str, ...] = get_args(LengthUnit)
Noise = Literal["variance", "std"]
NOISE_MODES: tuple[str, ...] = get_args(Noise)
Measure = Literal["resampled", "predicted"]
MEASURE_MODES: tuple[str, ...] = get_args(Measure)
#: which code runs a filter step (not a study setting: the study always runs the compiled one)
Kernel = Literal["numba", "numpy"]
KERNELS: tuple[str, ...] = get_args(Kernel)
GazeController = Literal["natural", "paper"]
GazeSelection = Literal["largest_cloud", "tie_break_acceleration"]
#: natural = the study's defaults; paper = every deviation from the paper literal (study/config.py expands it)
EngagementPreset = Literal["natural", "paper"]
ENGAGEMENT_PRESETS: tuple[str, ...] = get_args(EngagementPreset)
NModeHead = Literal["still", "face"]

# engagement: Approximate imitation (Algorithm 2)
ImitationMethod = Literal["algorithm2", "direction"]
IMITATION_METHODS: tuple[str, ...] = get_args(ImitationMethod)
ImitationStyle = Literal["anatomical", "mirror"]
IMITATION_STYLES: tuple[str, ...] = get_args(ImitationStyle)
TorsoReference = Literal["auto", "world", "clip"]
TORSO_REFERENCES: tuple[str, ...] = get_args(TorsoReference)

# survey
ItemKind = Literal["likert", "text"]
#: points of every Likert item (1 = low .. 7 = high)
LIKERT_POINTS = 7
YesNo = Literal["yes", "no"]

# recruiting platforms (rlfd_study.platforms registers one implementation per name)
PlatformName = Literal["mturk", "prolific"]
