"""kinecert from Python (notebooks, scripts): :func:`check`, :func:`load` and :func:`recheck`.

    >>> import kinecert
    >>> report = kinecert.check("examples/linkages/watt.toml")
    >>> report                                  # a short table, never a certificate dump
    >>> claim = report.claims[0]
    >>> claim.verdict, claim.figures["max_deviation"]
    ('PROVED', Interval([0.0026832914739, 0.00268329147645]))

The verdicts are those of ``kinecert check`` (the same claim deciders, budgets and certificates);
figures come as Python values: exact ``Fraction`` for every number the command line prints as text
(decimals are read exactly, ``"0.1"`` is 1/10), :class:`Interval` for every ``{"lo", "hi"}``
enclosure (outward-rounded: the true value lies inside), ints and strings as they are. Bad input
raises ``kinecert.verify.errors.InputError`` (a ``ValueError``) naming the file, the field and the value.

Importing ``kinecert`` does not import this module (nor python-flint): ``kinecert.check`` and the
others are loaded on first use.
"""

from __future__ import annotations

import html
import os
import re
import tempfile
from dataclasses import dataclass, field, replace
from fractions import Fraction
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

__all__ = ["check", "load", "recheck", "Report", "ClaimReport", "Design", "Interval", "RecheckReport"]

_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?(?:/\d+)?\Z")


# values -------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Interval:
    """A certified enclosure [lo, hi] (exact Fractions; None: unbounded on that side), in ``unit`` when
    it is an angle. Other keys of the figure (``complete``, ``reason``, ``over``) are in ``extra`` and
    readable as attributes (``covered.complete``)."""

    lo: Fraction | None
    hi: Fraction | None
    unit: str | None = None
    extra: Mapping[str, Any] = field(default_factory=dict, compare=False)

    def __contains__(self, value) -> bool:
        q = Fraction(value)
        return (self.lo is None or self.lo <= q) and (self.hi is None or q <= self.hi)

    def __getattr__(self, name: str):
        extra = self.__dict__.get("extra", {})
        if name in extra:
            return extra[name]
        raise AttributeError(name)

    @property
    def width(self) -> Fraction | None:
        return None if self.lo is None or self.hi is None else self.hi - self.lo

    @property
    def mid(self) -> Fraction | None:
        return None if self.lo is None or self.hi is None else (self.lo + self.hi) / 2

    def __repr__(self) -> str:
        return f"Interval({self})"

    def __str__(self) -> str:
        lo = "-∞" if self.lo is None else _decimal(self.lo)
        hi = "∞" if self.hi is None else _decimal(self.hi)
        return f"[{lo}, {hi}]" + (f" {self.unit}" if self.unit else "")


def _decimal(q: Fraction) -> str:
    if q.denominator == 1 or len(str(q)) <= 12:
        return str(q)
    return f"{float(q):.12g}"


def _value(value):
    """A figure of the JSON record as a Python value (see the module docstring)."""
    if isinstance(value, dict):
        if "lo" in value and "hi" in value:
            rest = {k: _value(v) for k, v in value.items() if k not in ("lo", "hi", "unit")}
            return Interval(_value(value["lo"]), _value(value["hi"]), value.get("unit"), rest)
        return {k: _value(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_value(v) for v in value]
    if isinstance(value, str) and _NUMBER.match(value):
        return Fraction(value)
    return value


# results ------------------------------------------------------------------------------------------
@dataclass(repr=False)
class ClaimReport:
    """One claim's outcome: ``verdict`` and ``expect`` ("PROVED", "REFUTED", "UNDECIDED"), the
    ``reason`` when UNDECIDED, ``figures`` (Python values), the sealed ``certificate`` document (None
    when UNDECIDED) and its ``certificate_path`` when it was written (``check(..., out=DIR)``);
    ``record`` is the claim's JSON object exactly as ``kinecert check --json`` prints it."""

    index: int
    kind: str
    verdict: str
    expect: str
    reason: str | None
    figures: dict
    certificate: dict | None
    certificate_path: Path | None
    record: dict
    summary: str

    @property
    def as_expected(self) -> bool:
        return self.verdict == self.expect

    def __repr__(self) -> str:
        mark = "" if self.as_expected else f" (expected {self.expect})"
        return f"<claim {self.index} {self.kind}: {self.verdict}{mark} — {self.summary}>"


@dataclass(repr=False)
class Report:
    """The outcome of :func:`check` for one design: ``claims`` in order, and the design checked."""

    path: str | None
    format: str
    name: str
    claims: list[ClaimReport]
    design: "Design"

    @property
    def verdicts(self) -> list[str]:
        return [c.verdict for c in self.claims]

    @property
    def as_expected(self) -> bool:
        return all(c.as_expected for c in self.claims)

    def summary(self) -> str:
        from .report import VERDICTS, plural

        counts = {v: self.verdicts.count(v) for v in VERDICTS}
        text = f"{plural(len(self.claims), 'claim')}: " + ", ".join(f"{n} {v}" for v, n in counts.items() if n)
        differ = [f"#{c.index} ({c.verdict}, expected {c.expect})" for c in self.claims if not c.as_expected]
        return text + (f" — not as expected: {'; '.join(differ)}" if differ else " — all as expected")

    def __repr__(self) -> str:
        from .report import printable

        where = printable(self.path or "<text>")
        lines = [f"kinecert.check: {where} — {printable(self.name)} ({self.format})"]
        for c in self.claims:
            mark = "" if c.as_expected else f" ≠ expected {c.expect}"
            lines.append(f"  #{c.index} {c.kind:<18} {c.verdict:<9}{mark}  {printable(c.summary)}")
            if c.certificate_path is not None:
                lines.append(f"     certificate {printable(c.certificate_path)}")
        lines.append(self.summary())
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        esc = html.escape
        colours = {"PROVED": "#1a7f37", "REFUTED": "#9a6700", "UNDECIDED": "#8250df"}
        rows = []
        for c in self.claims:
            mark = "" if c.as_expected else f" <b style='color:#cf222e'>≠ expected {esc(c.expect)}</b>"
            cert = "" if c.certificate_path is None else f"<br><small>{esc(str(c.certificate_path))}</small>"
            rows.append(f"<tr><td>{c.index}</td><td>{esc(c.kind)}</td>"
                        f"<td style='color:{colours.get(c.verdict, 'inherit')}'><b>{esc(c.verdict)}</b>{mark}</td>"
                        f"<td style='text-align:left'>{esc(c.summary)}{cert}</td></tr>")
        head = (f"<p><b>{esc(self.name)}</b> <code>{esc(self.path or '<text>')}</code> "
                f"({esc(self.format)})</p>")
        table = ("<table><thead><tr><th>#</th><th>kind</th><th>verdict</th><th>result</th></tr></thead>"
                 f"<tbody>{''.join(rows)}</tbody></table>")
        return f"<div>{head}{table}<p>{esc(self.summary())}</p></div>"


@dataclass(repr=False)
class Design:
    """A parsed and validated design file (no claim decided): ``path``, ``format``, ``name``, ``claims``
    (index, kind, expect and the claim's own fields), and ``model`` (the domain's model object)."""

    parsed: Any   # kinecert.verify.designfile.Design

    @property
    def path(self) -> str:
        return self.parsed.path

    @property
    def format(self) -> str:
        return self.parsed.format

    @property
    def name(self) -> str:
        return self.parsed.name

    @property
    def model(self):
        return self.parsed.model

    @property
    def claims(self) -> list[dict]:
        return [{"index": c.index, "kind": c.kind, "expect": c.expect.value, "fields": dict(c.fields)}
                for c in self.parsed.claims]

    def __repr__(self) -> str:
        from .report import plural, printable

        claims = ", ".join(f"#{c['index']} {c['kind']} (expect {c['expect']})" for c in self.claims)
        return (f"kinecert.load: {printable(self.path)} — {printable(self.name)} ({self.format}), "
                f"{plural(len(self.claims), 'claim')}: {printable(claims)}")

    def _repr_html_(self) -> str:
        esc = html.escape
        items = "".join(f"<li>#{c['index']} {esc(c['kind'])} (expect {esc(c['expect'])})</li>" for c in self.claims)
        return f"<div><b>{esc(self.name)}</b> <code>{esc(self.path)}</code> ({esc(self.format)})<ul>{items}</ul></div>"


class RecheckReport(list):
    """The independent checker's reports (``kinecert.certificates.check.Report``: path, valid, kind,
    verdict, claim, established, reasons, unverified_assumptions), one per certificate."""

    @property
    def valid(self) -> bool:
        return bool(self) and all(r.valid for r in self)

    def __repr__(self) -> str:
        from .report import plural, printable

        lines = []
        for r in self:
            status = "VALID" if r.valid else "UNREADABLE" if r.unreadable else "INVALID"
            lines.append(f"{status:10} {printable(r.path)}  {printable(r.kind or '-')} {printable(r.verdict or '-')}")
            if r.established:
                lines.append(f"    established: {printable(r.established)}")
            lines += [f"    reason: {printable(x)}" for x in r.reasons]
        valid = sum(1 for r in self if r.valid)
        lines.append(f"{valid} of {plural(len(self), 'certificate')} valid" if self else "no certificates found")
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        esc = html.escape
        rows = "".join(
            f"<tr><td><b>{'VALID' if r.valid else 'UNREADABLE' if r.unreadable else 'INVALID'}</b></td>"
            f"<td><code>{esc(str(r.path))}</code></td><td>{esc(r.kind or '-')}</td><td>{esc(r.verdict or '-')}</td>"
            f"<td style='text-align:left'>{esc(r.established or '; '.join(r.reasons))}</td></tr>" for r in self)
        return ("<table><thead><tr><th>status</th><th>certificate</th><th>kind</th><th>verdict</th>"
                f"<th>established</th></tr></thead><tbody>{rows}</tbody></table>")


# the functions ------------------------------------------------------------------------------------
def _is_text(source) -> bool:
    return isinstance(source, str) and "\n" in source


def load(source) -> Design:
    """Parse and validate a design file (a path) or TOML text (a string holding a newline); no proofs.

    Raises InputError naming the file (``<text>`` for text), the field and the value.
    """
    from .formats import load_design

    if isinstance(source, Design):
        return source
    if _is_text(source):
        with tempfile.TemporaryDirectory(prefix="kinecert-") as folder:
            path = Path(folder) / "design.toml"
            path.write_text(source, encoding="utf-8")
            try:
                parsed = load_design(path)
            except Exception as exc:
                _relocate(exc, str(path))
                raise
        return Design(replace(parsed, path="<text>"))
    return Design(load_design(os.fspath(source)))


def _relocate(exc: Exception, temporary: str) -> None:
    """An InputError about the temporary file of TOML text is reported as about ``<text>``."""
    from kinecert.verify.errors import InputError

    if isinstance(exc, InputError) and exc.file == temporary:
        exc.in_file("<text>")


def check(source, *, seconds: float | None = None, max_boxes: int | None = None, max_prec: int | None = None,
          out: str | os.PathLike | None = None, progress: Callable[[str, float, float | None], None] | None = None
          ) -> Report:
    """Decide every claim of one design — a path, TOML text (a string holding a newline) or a
    :func:`load` result — as ``kinecert check`` does, and return a :class:`Report`.

    Budgets: ``seconds``, ``max_boxes`` and ``max_prec`` per claim, caps as on the command line
    (default: those of ``kinecert check``; a claim's own budgets can only lower them). Certificates:
    always in the report (sealed documents, the bytes ``kinecert recheck`` reads); written to the
    folder ``out`` only when it is given (named as ``kinecert check`` names them). ``progress``: a
    callback ``(stage, done, total)``: ``("claim", index, number of claims)`` as each claim starts,
    then the rate-limited ticks of its loops (``"branch"``, ``"deviation"``, ``"paving"``).
    """
    from kinecert.certificates.canonical import seal
    from kinecert.verify.verdicts import Options

    from .run_check import _write_certificates, decide
    from .report import claim_summary

    design = load(source)
    default = Options()
    options = Options(seconds or default.seconds, max_boxes or default.max_boxes, max_prec or default.max_prec,
                      progress=progress)
    results = decide(design.parsed, options)
    paths: dict[int, str] = {}
    if out is not None:
        stem = "design" if design.path == "<text>" else Path(design.path).stem
        written = _write_certificates(results, Path(out), stem)
        paths = {index: str(Path(out) / Path(p).name) for index, p in written.items()}
    claims = []
    for r in results:
        record = {"id": r.index, "kind": r.kind, "verdict": r.verdict.value, "expect": r.expect.value,
                  "reason": r.reason, "figures": r.figures, "certificate": paths.get(r.index)}
        claims.append(ClaimReport(r.index, r.kind, r.verdict.value, r.expect.value, r.reason, _value(r.figures),
                                  None if r.certificate is None else seal(r.certificate),
                                  Path(paths[r.index]) if r.index in paths else None, record,
                                  claim_summary(record, design.parsed)))
    return Report(None if design.path == "<text>" else design.path, design.format, design.name, claims, design)


def recheck(paths: str | os.PathLike | Iterable[str | os.PathLike]) -> RecheckReport:
    """Re-verify certificates (files, or folders: every ``*.json`` below) with the independent checker."""
    from kinecert.certificates.check import recheck_paths

    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    return RecheckReport(recheck_paths([os.fspath(p) for p in paths]))
