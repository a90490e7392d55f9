"""Recruiting platforms: one seam (:class:`~rlfd_study.platforms.base.Platform`), one module per platform.

A study names its platform (``platform:`` in the study YAML); :func:`get_platform` gives it
as a value and the commands never ask which one it is. A new platform is one module (or
package) here implementing the protocol, added to :data:`PLATFORMS` under its name (and to
the ``platform`` choices of :class:`~rlfd_study.study.config.StudyConfig`; a test keeps the
two equal).
"""

from __future__ import annotations

from rlfd_study.errors import InputError
from rlfd_study.platforms.base import Platform
from rlfd_study.platforms.mturk.platform import MTurk
from rlfd_study.platforms.prolific.platform import Prolific

#: every registered platform by name
PLATFORMS: dict[str, Platform] = {MTurk.name: MTurk(), Prolific.name: Prolific()}


def get_platform(name: str) -> Platform:
    """The platform registered as ``name`` (an unknown name is an ``InputError`` at ``platform``)."""
    try:
        return PLATFORMS[name]
    except KeyError:
        raise InputError(
            f"unknown platform {name!r}; expected one of {', '.join(sorted(PLATFORMS))}", field="platform"
        ) from None


__all__ = ["PLATFORMS", "Platform", "get_platform"]
