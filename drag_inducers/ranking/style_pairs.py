"""Does connection style 2 beat style 1, frame by frame?

The rig built each of its five frames (``a`` .. ``e``) in both connection
styles and measured the along-rib style (``a.2``) above the between-ribs one
(``a.1``) for every frame, by up to 20.8 % (spec section 7).  This module
sets any source of torques (a model, the CFD of the spinning tail, the
measurement) against that finding.

A *pair* is two designs named ``<frame>.1`` and ``<frame>.2`` (the rig's
names; any design named so is paired).  For each source that gives both
torques of a pair:

* ``gain = tau_2 / tau_1 - 1``;
* style 2 *beats* style 1 when ``tau_2 > tau_1`` and the two are not equal
  within ``drag_inducers.ranking.agreement.TIE_REL_TOL`` (for n >= 3 ribs the point
  and mass-averaged models give both styles the same torque, a tie, which is
  no win);
* the pair is *separated* when the intervals ``tau +- u`` do not overlap
  (``drag_inducers.ranking.separation``, the rule the ranking uses), and None when
  either torque has no stated uncertainty.

Linear in the number of designs.  SI; torques in N m.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

import numpy as np

from drag_inducers.ranking.agreement import TIE_REL_TOL
from drag_inducers.ranking.separation import overlap_counts

__all__ = ["STYLE_PAIR_RULE", "style_comparison", "style_pairs"]

_PAIRED = re.compile(r"^(?P<frame>.+)\.(?P<style>[12])$")

#: The rule, as a record states it.
STYLE_PAIR_RULE = ("designs <frame>.1 and <frame>.2 are the frame's two connection styles; style 2 beats "
                   "style 1 when its torque is larger (not equal within a relative 1e-9); a pair is separated "
                   "when the intervals torque +- uncertainty do not overlap")


def style_pairs(names) -> list[tuple[str, str, str]]:
    """``(frame, style-1 design, style-2 design)`` for every frame both of whose
    designs are among ``names``, in frame order."""
    present = set(names)
    frames = sorted({m["frame"] for m in map(_PAIRED.match, present) if m})
    return [(frame, f"{frame}.1", f"{frame}.2") for frame in frames
            if f"{frame}.1" in present and f"{frame}.2" in present]


def _beats(first: float, second: float) -> bool:
    return second > first and abs(second - first) > TIE_REL_TOL * max(abs(first), abs(second))


def style_comparison(torques_Nm: Mapping[str, Mapping[str, float]],
                     uncertainty_Nm: Mapping[str, Mapping[str, float | None]] | None = None) -> dict | None:
    """Style 2 against style 1 for every frame and every source of torques.

    Parameters
    ----------
    torques_Nm : mapping of str to mapping of str to float
        Source (``"tau_amv"``, ``"tau_cfd"``, ``"measured"``) -> design name
        -> torque, N m.
    uncertainty_Nm : mapping of the same shape, optional
        Source -> design -> uncertainty of that torque (None or missing: not
        stated).

    Returns
    -------
    dict or None
        ``frames``: one entry per pair, ``frame``, ``style_1``, ``style_2``
        and ``by_source`` (source -> ``style_1_Nm``, ``style_2_Nm``,
        ``gain``, ``style_2_beats``, ``separated``); ``summary``: source ->
        ``frames`` (pairs it gives both torques of), ``style_2_beats`` and
        ``separated_and_beats`` counts; ``rule``.  None when no pair is
        present.
    """
    uncertainty_Nm = uncertainty_Nm or {}
    names = {name for values in torques_Nm.values() for name in values}
    pairs = style_pairs(names)
    if not pairs:
        return None
    frames = []
    summary = {source: {"frames": 0, "style_2_beats": 0, "separated_and_beats": 0} for source in torques_Nm}
    for frame, first, second in pairs:
        by_source = {}
        for source, values in torques_Nm.items():
            if first not in values or second not in values:
                continue
            t1, t2 = float(values[first]), float(values[second])
            spread = uncertainty_Nm.get(source, {})
            u1, u2 = spread.get(first), spread.get(second)
            separated = None
            if u1 is not None and u2 is not None:
                separated = bool(overlap_counts(np.array([t1, t2]), np.array([float(u1), float(u2)]))[0] == 0)
            beats = _beats(t1, t2)
            by_source[source] = {"style_1_Nm": t1, "style_2_Nm": t2, "gain": t2 / t1 - 1.0,
                                 "style_2_beats": beats, "separated": separated}
            counts = summary[source]
            counts["frames"] += 1
            counts["style_2_beats"] += int(beats)
            counts["separated_and_beats"] += int(beats and bool(separated))
        frames.append({"frame": frame, "style_1": first, "style_2": second, "by_source": by_source})
    return {"frames": frames, "summary": {k: v for k, v in summary.items() if v["frames"]}, "rule": STYLE_PAIR_RULE}
