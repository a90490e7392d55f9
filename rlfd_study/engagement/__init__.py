"""Engagement cues (paper Section 3): Instant attention, gaze, Approximate imitation, modes."""
