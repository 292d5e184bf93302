"""The recommendation's default risk target (issue 14 item 4, docs/evidence.md section 7).

The rule itself, with the evidence behind it, is
:func:`fwland.study.recommend.recommend_with_evidence` (over the per-segment evidence
:mod:`fwland.study.evidence_report` builds); this module holds the target only, so that the
plan and the command line share one value.

**Default target: 0.1 per 1000 flights (1 in 10 000).** A disarm in the air stops the motor,
which for a small fixed wing is a likely loss of the aircraft; small unmanned aircraft are lost
at about 1 in 1000 flights from all causes together, so a land-detector setting should add at
most a tenth of that. It is the figure issue 14 asks a user to be able to state, and a
10 000-flight study can show it through the tail of the margins (counts alone need about
30 000 flights without an event: the rule of three).
"""

from __future__ import annotations

#: The default target, per 1000 flights (module docstring).
DEFAULT_MAX_RISK_PER_1000_FLIGHTS = 0.1
