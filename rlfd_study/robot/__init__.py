"""Pepper: joint table (pure data) and the MJCF model in ``robots/pepper.xml``."""
