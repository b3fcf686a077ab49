"""Kind partial: what was established for a claim that stays UNDECIDED (e.g. the certified part of a branch
that stops at a singular configuration).

The certificate's verdict is UNDECIDED and asserts nothing about its claim; its parts are full certificates
checked by these same rules, and the sentence states exactly what they establish. The producer's reason
for stopping is printed as the producer's, unverified. With a design, the checker rebuilds the model (as
for every design certificate) and every part must be about the same system (problem) as the partial
certificate, so the parts' sentences are about the design's model.
"""

from __future__ import annotations

from .reading import _Invalid, _object, _str
from .sentences import _brief, _quote


class PartialKind:
    """Methods of the document checker (document._Check) for kind partial."""

    def _kind_partial(self, data) -> None:
        data = _object(data, "data", ("parts", "reason"))
        reason = _str(data["reason"], "data.reason")
        parts = self.read.count(data["parts"], "data.parts", "parts")
        if not parts:
            raise _Invalid("data.parts", "a partial certificate needs at least one part (what was established)")
        established = []
        for k, part in enumerate(parts):
            path = f"data.parts[{k}]"
            child = self._check_part(part, path)
            if self.model is not None and part.get("problem") != self.doc["problem"]:
                self.fail(f"{path}.problem", "is not the partial certificate's problem (the design's model)")
            established.append(f"[{k}] {child.established}")
        about = f"the design {_quote(self.doc['design']['name'])}'s " if self.model is not None else "its "
        self.conclude(dict(self.claim), {"UNDECIDED"},
                      f"nothing is decided about {about}claim {_brief(self.claim)}; what was established: "
                      + "; ".join(established) + f" (the producer's reason, not verified: {_quote(reason)})")
