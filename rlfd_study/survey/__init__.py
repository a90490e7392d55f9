"""The MTurk survey: HIT layout and HTMLQuestion (layout.py), local preview server (preview.py)."""
