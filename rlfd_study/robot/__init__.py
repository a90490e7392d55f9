"""Pepper: joint table (pure data) and the MJCF model in ``rlfd_study/data/robots/pepper.xml``."""
