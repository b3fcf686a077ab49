"""Composite certificates: several certificates combined into one claim (their conjunction).

:func:`combine` seals each part (a part that already carries a ``sha256`` must match it: a tampered
part is refused, never resealed), re-checks each with the independent checker
(``kinecert.certificates.check``, the allowed direction verify -> certificates) and refuses to
combine an invalid part, measures the nesting depth (the checker accepts documents nested at most
``MAX_DEPTH`` deep, the composite itself being level 1) and builds the document through
:func:`kinecert.verify.solve.proofs.composite_certificate`. The claim of the result is the conjunction
of the parts' claims; the checker reports the parts' unverified assumptions with their own.
"""

from __future__ import annotations

from typing import Sequence

from kinecert.certificates.canonical import seal, seal_digest

from ..errors import InputError

__all__ = ["MAX_DEPTH", "combine", "depth"]

MAX_DEPTH = 4


def depth(doc: dict) -> int:
    """Levels of documents: 1 for a plain certificate, 1 + the deepest part for a composite."""
    if doc.get("kind") != "composite":
        return 1
    return 1 + max((depth(p) for p in doc.get("data", {}).get("parts", [])), default=0)


def combine(parts: Sequence[dict], claim: dict | None, prov: dict, verdict: str = "PROVED", *,
            recheck: bool = True) -> dict:
    """One composite certificate (unsealed) whose parts are ``parts`` (sealed on the way in)."""
    from . import proofs

    if not parts:
        raise InputError("a composite needs at least one part", field="parts")
    sealed = []
    for k, part in enumerate(parts):
        if not isinstance(part, dict):
            raise InputError(f"a part is a certificate document, got {type(part).__name__}", field=f"parts[{k}]")
        if "sha256" in part and part["sha256"] != seal_digest(part):
            raise InputError("the part's sha256 does not match its content (tampered?)", field=f"parts[{k}]")
        sealed.append(seal(part))
    levels = 1 + max(depth(p) for p in sealed)
    if levels > MAX_DEPTH:
        raise InputError(f"documents would nest {levels} deep, over the checker's limit {MAX_DEPTH}", field="parts")
    if recheck:
        from kinecert.certificates.check import check_document

        for k, part in enumerate(sealed):
            report = check_document(part)
            if not report.valid:
                raise InputError("invalid part: " + "; ".join(report.reasons[:3]), field=f"parts[{k}]")
    return proofs.composite_certificate(sealed, claim, verdict, prov)
