"""Amazon Mechanical Turk (and Turkle, its open-source stand-in, which reads the same files).

Task files: ``hit_layout_<phase>.html`` (the layout fragment) and ``hit_question_<phase>.xml``
(an HTMLQuestion, :mod:`.question`); per-participant file: the batch input CSV
``mturk_batch_<phase>.csv`` (:mod:`.batch`); results: the batch results download
(:mod:`.results`); workers: WorkerId lists and the requester site's worker CSV
(:mod:`.workers`). :class:`~.platform.MTurk` (:mod:`.platform`) puts them behind :class:`~rlfd_study.platforms.base.Platform`.
"""
