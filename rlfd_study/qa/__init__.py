"""Behaviour QA of rendered stimuli: per-stimulus metric functions, qa.csv / qa.md, timelines."""
