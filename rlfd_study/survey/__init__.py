"""The survey: its layout fragment (layout.py; the platform wraps it: rlfd_study.platforms), local preview server (preview.py)."""
