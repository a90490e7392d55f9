"""The paper's reported results (Sections 4.2-4.3), the defaults of ``simulate-responses``.

:data:`PAPER_MEANS_YAML` is written in the format of ``--means FILE`` (copy it to start a
file of your own). Per phase: ``participants`` (the paper's n, with which a reported F
is turned into the within-participant correlation) and ``demographics``; per survey item
the mean and SD of the 7-point rating per level of the factor (the mode in the main
study, the delay in seconds in the pilot), optionally the paper's ``F`` and ``eta2`` and
a ``correlation`` (the share of a participant's random effect in the rating variance,
which sets how much the ANOVA's error term shrinks; without it, it is calibrated from
``F``, else 0.5).

Every value the paper does not report is marked ``assumed:`` with the reason it was
chosen. Two things in the paper itself are worth knowing:

* the attention manipulation check and the engagement rating are reported with the same
  numbers (N 2.53/1.83, A 5.53/1.85, AI 6.17/1.11, F(3, 141) = 153.79, eta2 = .80);
* the reported eta squared values are larger than the partial eta squared their F and
  df imply (``F df1 / (F df1 + df2)``: .77, .69, .77, .73 for engagement, acceptability,
  capability, expectation; .81 for the imitation check; .75 for the pilot).
"""

from __future__ import annotations

PAPER_MEANS_YAML = """\
# Reported means and SDs of the paper (Section 4.3 main study, Section 4.2 pilot).
main:
  participants: 48
  demographics: {mean_age: 30.9, sd_age: 8.0, female: 0.125}   # 6 of 48 female; sd_age assumed
  items:
    engagement:
      F: 153.79
      eta2: 0.80
      levels:
        N:  {mean: 2.53, sd: 1.83}
        A:  {mean: 5.53, sd: 1.85}
        I:  {mean: 5.78, sd: 1.03}
        AI: {mean: 6.17, sd: 1.11}
    acceptability:
      F: 102.89
      eta2: 0.73
      levels:
        N:  {mean: 2.20, sd: 1.60}
        A:  {mean: 4.02, sd: 1.78}
        I:  {mean: 4.62, sd: 1.44}
        AI: {mean: 5.58, sd: 1.39}
    capability:
      F: 155.25
      eta2: 0.80
      levels:
        N:  {mean: 2.10, sd: 1.45}
        A:  {mean: 4.13, sd: 1.70}
        I:  {mean: 4.88, sd: 1.49}
        AI: {mean: 5.63, sd: 1.21}
    expectation:
      F: 125.38
      eta2: 0.76
      levels:
        N:  {mean: 2.02, sd: 1.59}
        A:  {mean: 3.70, sd: 1.94}
        I:  {mean: 4.40, sd: 1.63}
        AI: {mean: 5.73, sd: 1.47}
    appropriateness:
      correlation: 0.5
      assumed: "no F reported; correlation 0.5 assumed"
      levels:
        N:  {mean: 3.35, sd: 2.08}
        A:  {mean: 4.48, sd: 2.10}
        I:  {mean: 5.10, sd: 1.60, assumed: "not reported; between A and AI (H3: imitation improves the assessment, attention does not)"}
        AI: {mean: 5.93, sd: 1.00}
    attention_check:
      F: 153.79
      eta2: 0.80
      levels:
        N:  {mean: 2.53, sd: 1.83}
        A:  {mean: 5.53, sd: 1.85}
        I:  {mean: 3.60, sd: 1.80, assumed: "not reported; the imitating robot moves its head too, less than A"}
        AI: {mean: 6.17, sd: 1.11}
    imitation_check:
      F: 197.45
      eta2: 0.84
      levels:
        N:  {mean: 1.88, sd: 1.57}
        A:  {mean: 2.60, sd: 1.60, assumed: "not reported; only the head moves in A-mode, a little above N"}
        I:  {mean: 4.98, sd: 1.33}
        AI: {mean: 6.05, sd: 1.22}
pilot:
  participants: 30
  demographics: {mean_age: 35.5, sd_age: 9.0, female: 0.4}   # 12 of 30 female; sd_age assumed
  items:
    learning:
      F: 88.37
      eta2: 0.76
      assumed: "the paper plots but does not list the pilot means; the values below are assumptions"
      levels:
        0.5: {mean: 2.90, sd: 1.45, assumed: "1.0 s rated highest; 0.5 s far below it (the paper notes the 0.5-1.0 gap exceeds the 1.0-2.0 gap)"}
        1.0: {mean: 5.95, sd: 1.10, assumed: "about 70% agree or strongly agree, as the paper reports"}
        2.0: {mean: 4.35, sd: 1.50, assumed: "between 0.5 s and 1.0 s, significantly below 1.0 s"}
"""


def paper_means() -> dict:
    """The parsed :data:`PAPER_MEANS_YAML`."""
    import yaml

    return yaml.safe_load(PAPER_MEANS_YAML)
