"""Prolific, with the survey on a Turkle server the lab hosts.

Prolific hosts no tasks: it sends each participant to the study's URL with ``PROLIFIC_PID``,
``STUDY_ID`` and ``SESSION_ID`` and expects them back at its completion URL. The study URL
is Turkle's "accept the next task" of the study's batch (one row per counterbalanced
sequence, one assignment per row, no login), so each arrival takes the next sequence.
Task files: ``prolific_layout_<phase>.html`` (today's survey plus the three hidden fields and
the completion redirect, :mod:`.layout`); per-participant file: ``prolific_batch_<phase>.csv``
(MTurk's batch columns, :mod:`rlfd_study.platforms.mturk.batch`); results: Turkle's results
CSV, the Prolific id the participant's identity (:mod:`.results`); workers: Prolific id lists
and the block list (:mod:`.workers`). ``publish``/``collect`` talk to Turkle's REST API
(:mod:`.turkle_api`, :mod:`.publish`); :mod:`rlfd_study.platforms.turkle_prolific` is the
Django middleware the lab adds to Turkle.
"""
