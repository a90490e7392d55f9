"""rlfd-study: stimuli, designs, surveys and analysis for online studies of robot
learning-engagement cues (Instant attention and Approximate imitation)."""

__version__ = "0.1.0"
