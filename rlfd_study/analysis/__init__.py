"""Analysis of a platform's results: read (results), exclude (qc), test (stats), write (report).

``simulate`` makes synthetic results exports from means and SDs (by default the paper's,
``paper_means``) so the pipeline can be run and QC tested without workers. The commands
are ``rlfd-study analyze`` and ``rlfd-study simulate-responses`` (``cli``).
"""
