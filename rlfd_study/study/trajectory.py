"""The study's settings for Pepper's trajectory: the ``engagement`` section made into the
engagement layer's own dataclasses, and one skill's :class:`TrajectorySettings` (what
render, qa and trace share)."""

from __future__ import annotations

from rlfd_study.engagement.modes import TrajectorySettings
from rlfd_study.engagement.settings import EngagementSettings, FilterSettings, GazeSettings, ImitationSettings
from rlfd_study.study.config import EngagementConfig, StudyConfig


def engagement_settings(eng: EngagementConfig) -> EngagementSettings:
    """The engagement layer's settings of a study's ``engagement`` section, its preset
    expanded (:meth:`EngagementConfig.effective`, the one place a preset becomes settings; the
    compiled filter kernel: the study has no kernel choice)."""
    preset = eng.preset
    eng = eng.effective()
    return EngagementSettings(
        filters=FilterSettings(
            eng.particles, eng.alpha, eng.sigma_init, eng.length_unit, eng.noise, eng.measure, draws=eng.draws
        ),
        imitation=ImitationSettings(
            eng.imitation_method,
            eng.imitation_style,
            eng.correspondence,
            eng.imitation_torso_reference,
            eng.imitation_elbow_yaw_hold,
            eng.imitation_body_clearance,
        ),
        gaze=GazeSettings(**eng.gaze.model_dump()),
        n_mode_head=eng.n_mode_head,
        preset=preset,
    )


def trajectory_settings(
    cfg: StudyConfig, skill: str, *, delay_s: float, seed: int, keep_particles: bool = False
) -> TrajectorySettings:
    """The study's settings for ``skill``: its tracked joints, ``render.fps`` and
    ``render.distance_m``, the engagement with its correspondence resolved against the
    study file, the study's robot, the delay and the attention seed of the stimulus."""
    from rlfd_study.robot.registry import load_robot

    r = cfg.render
    return TrajectorySettings(
        delay_s=float(delay_s),
        fps=float(r.fps),
        engagement=engagement_settings(cfg.engagement_resolved()),
        tracked=list(cfg.skills[skill].tracked),
        seed=int(seed),
        distance_m=float(r.distance_m),
        keep_particles=bool(keep_particles),
        robot=load_robot(cfg.robot_ref()),
    )
