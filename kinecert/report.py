"""Human-readable output of the command line: the verdict table, its summary line and the progress bars (rich).

Every text that comes from an input (a design file, a certificate, a file name) is passed through
:func:`printable` before it is printed, and put in rich cells as plain ``Text`` (never as markup), so
that no input can add lines, colours or terminal commands to what the command line prints.

The table fits the console's width (a terminal's, else ``COLUMNS``, else 100 columns): one block per
design file (its path and name on a line of their own), one row per claim; columns are dropped or
folded into the result cell as the width shrinks, and text wraps only at spaces, so that a number is
never split.
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import sys
from fractions import Fraction
from pathlib import Path

_SHORT_ESCAPES = {"\\": "\\\\", "\n": "\\n", "\r": "\\r", "\t": "\\t"}
DEFAULT_WIDTH = 100   # off a terminal, without COLUMNS
VERDICTS = ("PROVED", "REFUTED", "UNDECIDED")
COLOURS = {"PROVED": "green", "REFUTED": "yellow", "UNDECIDED": "magenta"}


def printable(text) -> str:
    """``text`` (or ``str(text)``) with every character that is not printable escaped repr-style.

    Newlines, carriage returns and tabs become ``\\n``, ``\\r``, ``\\t``; every other character that
    ``str.isprintable`` refuses (C0 and C1 controls such as ESC, DEL, the Unicode line and paragraph
    separators, bidirectional overrides and other format characters, unassigned code points) becomes
    ``\\xhh``, ``\\uhhhh`` or ``\\Uhhhhhhhh``; a backslash becomes ``\\\\`` so that the escaping is one to
    one. Printable text, including letters of any script, is kept as it is.
    """
    text = text if isinstance(text, str) else str(text)
    if text.isprintable() and "\\" not in text:
        return text
    out = []
    for ch in text:
        if ch in _SHORT_ESCAPES:
            out.append(_SHORT_ESCAPES[ch])
        elif ch.isprintable():
            out.append(ch)
        else:
            code = ord(ch)
            out.append(f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}")
    return "".join(out)


def cell(text, style: str | None = None):
    """A table cell (rich ``Text``) showing ``text`` literally: escaped by :func:`printable`, never read as markup."""
    from rich.text import Text

    return Text(printable(text), style=style or "")


def plural(n: int, word: str, words: str | None = None) -> str:
    """``1 claim``, ``2 claims`` (``words`` for an irregular plural)."""
    return f"{n} {word if n == 1 else (words or word + 's')}"


# numbers and lines ------------------------------------------------------------------------------------
def _fraction(value) -> Fraction | None:
    try:
        return Fraction(str(value))
    except (ValueError, ZeroDivisionError):
        return None


def _coefficient(k: int, var: str, first: bool) -> str:
    sign = "-" if k < 0 else ""
    if not first:
        sign = " − " if k < 0 else " + "
    mag = abs(k)
    return f"{sign}{'' if mag == 1 else mag}{var}"


def line_text(a, b, c) -> str:
    """The line a x + b y + c = 0 as a person writes it: ``x = 27/8``, ``y = 4``, ``3x − 4y = 12``.

    ``a``, ``b``, ``c`` are exact numbers or their texts ("-27/8"); a line with an irrational (or
    unreadable) coefficient is shown as written.
    """
    qa, qb, qc = (_fraction(v) for v in (a, b, c))
    if qa is None or qb is None or qc is None or (qa == 0 and qb == 0):
        return f"({a}) x + ({b}) y + ({c}) = 0"
    if qb == 0:
        return f"x = {-qc / qa}"
    if qa == 0:
        return f"y = {-qc / qb}"
    scale = math.lcm(qa.denominator, qb.denominator, qc.denominator)
    ia, ib, ic = (int(q * scale) for q in (qa, qb, qc))
    g = math.gcd(ia, ib, ic)
    ia, ib, ic = ia // g, ib // g, ic // g
    if ia < 0:
        ia, ib, ic = -ia, -ib, -ic
    return f"{_coefficient(ia, 'x', True)}{_coefficient(ib, 'y', False)} = {-ic}"


def _figure_line(figures: dict) -> str | None:
    line = figures.get("line")
    if not line:
        return None
    text = line_text(line.get("a"), line.get("b"), line.get("c"))
    if line.get("inferred"):
        text += " (inferred)"
    elif line.get("fitted"):
        text += " (a least-squares fit)"
    return text


_PI_TEXT = re.compile(r"^(-?)(?:(\d+)(?:/(\d+))?\*)?pi$")


def angle_text(value) -> str:
    """An angle for a person: rationals as written, multiples of π as ``π``, ``2π``, ``-3π/4``, ``π/2``."""
    m = _PI_TEXT.match(str(value).replace(" ", ""))
    if not m:
        return str(value)
    sign, num, den = m.group(1), m.group(2), m.group(3)
    coefficient = "" if num in (None, "1") else num
    return f"{sign}{coefficient}π" + (f"/{den}" if den else "")


def _range_text(rng: dict | None) -> str:
    if not rng:
        return ""
    return f"θ ∈ [{angle_text(rng['lo'])}, {angle_text(rng['hi'])}] {rng.get('unit', 'rad')}"


def _approx(value: str | float) -> str:
    """A rounded decimal for an approximate display (3 decimals, no negative zero)."""
    v = round(float(value), 3)
    return f"{0.0 if v == 0 else v:.3f}"


# what each claim established, in words ------------------------------------------------------------
def _design_claim(design, index: int):
    """The parsed claim of the design's model (a linkage's StraightLine), or None."""
    for c in getattr(getattr(design, "model", None), "claims", ()) or ():
        if getattr(c, "index", None) == index:
            return c
    return None


def _claim_fields(design, index: int) -> dict:
    for c in getattr(design, "claims", ()) or ():
        if c.index == index:
            return c.fields
    return {}


def claim_summary(claim: dict, design=None) -> str:
    """One claim's result in words: what was proved or refuted, the certified bound beside the claim's
    tolerance (or "exact"), the line as an equation, robot poses rounded (marked ≈); for UNDECIDED, the
    reason and how far the proof got. ``claim`` is a JSON record of ``kinecert check``."""
    figures = claim.get("figures") or {}
    verdict = claim.get("verdict")
    if "count" in figures or "fk_solutions" in figures:
        return _robot_summary(claim, figures, _claim_fields(design, claim["id"]))
    if "branch_range_covered" in figures or "line" in figures:
        return _line_summary(claim, figures, _design_claim(design, claim["id"]))
    if getattr(design, "format", None) == "kinecert.mechanism/1" or "dim_W" in figures:
        return _screw_summary(claim, figures, _claim_fields(design, claim["id"]))
    if claim.get("reason"):
        return claim["reason"]
    text = ", ".join(f"{k} = {v}" for k, v in figures.items() if isinstance(v, (int, str)))
    return text or verdict or ""


def _robot_summary(claim: dict, figures: dict, fields: dict) -> str:
    poses = figures.get("fk_solutions") or []
    count = figures.get("count", len(poses))
    claimed = fields.get("count")
    head = plural(count, "pose") if isinstance(count, int) else f"{count} poses"
    if claimed is not None and claimed != count:
        head += f" (the claim says {claimed})"
    elif claimed is not None:
        head += " (as claimed)"
    parts = [head]
    if poses:
        shown = [f"({_approx(_mid(p['x']))}, {_approx(_mid(p['y']))}, {_approx(_mid(p['theta']))})" for p in poses]
        parts.append("(x, y, θ rad) ≈ " + ", ".join(shown))
    extra = []
    if "boxes" in figures:
        extra.append(plural(figures["boxes"], "box", "boxes"))
    if "seconds" in figures:
        extra.append(f"{figures['seconds']} s")
    text = ": ".join(parts[:2]) if len(parts) > 1 else parts[0]
    if claim.get("reason"):
        text = f"{claim['reason']}; {text}" if poses else claim["reason"]
    return text + (f" [{', '.join(extra)}]" if extra else "")


SCREW_WORDS = {"rank": "rank", "type": "c-ξ type", "mobility": "mobility", "overconstraint": "overconstraint",
               "singular": "singular"}


def _screw_summary(claim: dict, figures: dict, fields: dict) -> str:
    """``mobility = 3 (claimed 4), over Q(sqrt3)``; ``c-ξ type of platform.wrenches = 2-0-1-∞ (as claimed)``."""
    kind = claim.get("kind", "")
    what = SCREW_WORDS.get(kind, kind)
    if fields.get("of"):
        what += f" of {fields['of']}"
    found = figures.get("type") if kind == "type" else figures.get("value", figures.get("dim"))
    claimed = fields.get("equals")
    text = what
    if found is not None:
        text += f" = {found}"
        if claimed is not None:
            text += " (as claimed)" if str(claimed) == str(found) else f" (the claim says {claimed})"
    elif claimed is not None:
        text += f": the claim says {claimed}"
    if figures.get("field"):
        text += f", over {str(figures['field']).replace('sqrt', '√')}"
    if claim.get("reason"):
        text += f". Undecided: {claim['reason']}"
    return text


def _mid(enclosure: dict) -> float:
    return (float(enclosure["lo"]) + float(enclosure["hi"])) / 2


def _line_summary(claim: dict, figures: dict, sl) -> str:
    verdict = claim.get("verdict")
    tracer = getattr(sl, "tracer", None) or "the tracer"
    line = _figure_line(figures)
    tolerance = getattr(sl, "tolerance", None)
    dev = figures.get("max_deviation") or {}
    lo, hi = dev.get("lo"), dev.get("hi")
    rng = figures.get("branch_range_covered") or {}
    unit = rng.get("unit", "rad")
    claim_range = (f"θ ∈ [{angle_text(sl.range[0])}, {angle_text(sl.range[1])}] {unit}" if sl is not None
                   else _range_text(rng))
    head = f"{tracer} on {line}" if line else f"{tracer} on a line"
    if tolerance is None:   # an exact claim
        if verdict == "PROVED":
            text = f"{head}: distance ≡ 0, exact ({_method(figures)})"
        elif verdict == "REFUTED" and lo not in (None, "0"):
            text = f"{head}: distance ≥ {lo} > 0 at a certified configuration (exact claim)"
        elif verdict == "REFUTED":
            text = f"{tracer} on no line: three certified positions are not collinear (exact claim)"
        else:
            text = f"{head}: exact claim"
    else:
        bound = "max distance"
        if lo is not None and hi is not None:
            bound += f" ∈ [{lo}, {hi}]"
        elif lo is not None:
            bound += f" ≥ {lo}"
        if verdict == "PROVED":
            text = f"{head}: {bound} ≤ tolerance {tolerance}"
        elif verdict == "REFUTED":
            text = f"{head}: {bound} > tolerance {tolerance} (at a certified configuration)"
        else:
            text = f"{head}: {bound}, tolerance {tolerance}" if lo is not None else f"{head}: tolerance {tolerance}"
    if claim_range:
        text += f"; {claim_range}"
    if verdict == "UNDECIDED":
        if rng and not rng.get("complete", True):
            text += f"; branch certified only over {_range_text(rng)}"
        if claim.get("reason"):
            text += f". Undecided: {claim['reason']}"
    return text


def _method(figures: dict) -> str:
    method = figures.get("exact_method")
    return "tower-norm proof" if method == "tower-norm" else f"{method} proof" if method else "exact proof"


# the table ------------------------------------------------------------------------------------------
def console_width() -> int:
    """The width the table is laid out for: the terminal's, else ``COLUMNS``, else DEFAULT_WIDTH."""
    columns = os.environ.get("COLUMNS", "")
    if columns.isdigit() and int(columns) >= 40:
        return int(columns)
    if sys.stdout.isatty():
        try:
            return max(os.get_terminal_size(sys.stdout.fileno()).columns, 40)
        except OSError:
            pass
    return DEFAULT_WIDTH


def _console(width: int | None = None):
    from rich.console import Console

    return Console(file=sys.stdout, soft_wrap=False, width=width or console_width(),
                   highlight=False)


def _short_certificate(path: str | None, out_dir: str | os.PathLike | None) -> str:
    """A certificate's path relative to the certificate folder (else its file name)."""
    if not path:
        return "-"
    if out_dir is not None:
        try:
            return os.path.relpath(os.path.abspath(path), os.path.abspath(out_dir))
        except ValueError:   # another drive
            pass
    return Path(path).name


def summary_line(rows) -> str:
    """``27 claims in 25 files: 14 PROVED, 12 REFUTED, 1 UNDECIDED — all as expected`` (or which differ,
    and how many files were bad input)."""
    counts = {v: 0 for v in VERDICTS}
    differ, bad, files = [], [], 0
    for path, design, record in rows:
        files += 1
        if design is None:
            bad.append(printable(path))
            continue
        for claim in record["claims"]:
            counts[claim["verdict"]] = counts.get(claim["verdict"], 0) + 1
            if claim["verdict"] != claim["expect"]:
                differ.append(f"{printable(Path(str(path)).name)} #{claim['id']} "
                              f"({claim['verdict']}, expected {claim['expect']})")
    total = sum(counts.values())
    text = f"{plural(total, 'claim')} in {plural(files, 'file')}: "
    text += ", ".join(f"{counts[v]} {v}" for v in VERDICTS if counts[v]) or "no verdict"
    if differ:
        text += f" — {len(differ)} not as expected: " + "; ".join(differ)
    elif total:
        text += " — all as expected"
    if bad:
        text += f"; {plural(len(bad), 'file')} of bad input: " + ", ".join(bad)
    return text


RESULT_MIN = 50   # the result column is at least this wide, or the certificate folds into it


def _layout(width: int, certificate_width: int = 0) -> dict:
    """Which columns the table shows at ``width`` and how wide each fixed one is (the result column
    takes the rest). The certificate column is as wide as the longest certificate name shown
    (``certificate_width``), so that no name is folded: when that leaves the result column fewer than
    RESULT_MIN characters, the expected verdict and the certificate fold into the verdict and result
    cells instead; the kind is shown when there is room for it too."""
    def room(columns) -> int:   # what the result column gets: the rest, less two spaces between columns
        return width - sum(w for _, w in columns if w) - 2 * (len(columns) - 1)

    narrow = [("#", 3), ("verdict", 11), ("result", None)]
    medium = [("#", 3), ("verdict", 9), ("expected", 9), ("result", None),
              ("certificate", max(certificate_width, 11))]
    wide = medium[:1] + [("kind", 18)] + medium[1:]
    for columns in (wide, medium):
        if room(columns) >= RESULT_MIN + (30 if columns is wide else 0):
            return {"columns": columns, "fold": False}
    return {"columns": narrow, "fold": True}


def _claim_cells(claim: dict, design, out_dir, layout) -> list:
    from rich.text import Text

    names = [name for name, _ in layout["columns"]]
    verdict = claim["verdict"]
    expected = verdict == claim["expect"]
    vcell = cell(verdict, COLOURS.get(verdict))
    result = cell(claim_summary(claim, design))
    cert = _short_certificate(claim.get("certificate"), out_dir)
    if layout["fold"]:
        if not expected:
            vcell.append(Text(f"\n≠ {claim['expect']}", style="bold red"))
        if claim.get("certificate"):
            result.append(Text(f"\ncertificate: {printable(cert)}", style="dim"))
    values = {"#": cell(claim["id"]), "kind": cell(claim["kind"]), "verdict": vcell,
              "expected": cell(claim["expect"], None if expected else "bold red"), "result": result,
              "certificate": cell(cert)}
    return [values[name] for name in names]


def _bad_cells(record: dict, layout) -> list:
    err = record["error"]
    detail = f"{err['field']}: {err['message']}" if err["field"] else err["message"]
    values = {"verdict": cell("BAD INPUT", "bold red"), "result": cell(detail)}
    return [values.get(name, cell("-")) for name, _ in layout["columns"]]


def _file_heading(path, design, width: int):
    """The file's path (never shortened) and the design's name (cut with … to fit the line)."""
    from rich.text import Text

    head = Text(printable(path), style="bold")
    if design is not None:
        name = printable(design.name)
        room = width - len(head) - 2
        if len(name) > room:   # cut at a space (never inside a word or a number)
            cut = name.rfind(" ", 0, room - 1)
            name = name[:cut].rstrip() + " …" if room >= 12 and cut > 0 else ""
        if name:
            head.append(Text(f"  {name}", style="dim"))
    return head


def claim_table(rows, out_dir: str | os.PathLike | None = None, console=None) -> None:
    """Print the verdict table of ``kinecert check`` and its summary line on stdout.

    ``rows``: (path, design or None, JSON record) per input file; ``out_dir`` the certificate folder
    (certificates are shown relative to it); ``console`` a rich Console (default: stdout, at
    :func:`console_width`). One block per file: its path and name on a line, then its claims, in
    columns of the same widths for every file (see :func:`_layout`); the summary line last.
    """
    from rich import box
    from rich.table import Table
    from rich.text import Text

    console = console or _console()
    shown = [len(printable(_short_certificate(c.get("certificate"), out_dir)))
             for _, design, record in rows if design is not None for c in record["claims"]]
    layout = _layout(console.width, max(shown, default=0))

    def table(header: bool) -> Table:
        t = Table(box=box.SIMPLE_HEAD if header else None, show_edge=False, pad_edge=False, expand=True,
                  show_header=header)
        for name, width in layout["columns"]:
            if width is None:
                t.add_column(name, ratio=1, min_width=30, overflow="fold")
            else:
                t.add_column(name, width=width, no_wrap=name != "certificate", overflow="fold",
                             justify="right" if name == "#" else "left")
        return t

    console.print(Text("kinecert check", style="bold"))
    console.print(table(True))
    for path, design, record in rows:
        console.print(_file_heading(path, design, console.width))
        block = table(False)
        if design is None:
            block.add_row(*_bad_cells(record, layout))
        else:
            for claim in record["claims"]:
                block.add_row(*_claim_cells(claim, design, out_dir, layout))
        console.print(block)
    where = f" (certificates in {printable(out_dir)}/)" if out_dir is not None else ""
    console.print(Text(summary_line(rows) + where))


# progress ---------------------------------------------------------------------------------------
class _NoProgress:
    def file(self, path) -> None:
        pass

    def design(self, design) -> None:
        pass

    def advance(self) -> None:
        pass

    tick = None


class _Progress:
    """Two bars on stderr: the files, and the current claim's stage (branch pieces, deviation leaves,
    paving boxes)."""

    def __init__(self, bar, files: int):
        self.bar = bar
        self.files = bar.add_task("files", total=files)
        self.inner = bar.add_task("", total=None, visible=False)
        self.where = self.label = ""
        self.kinds: dict[int, str] = {}

    def file(self, path) -> None:
        self.where = escape_text(path)
        self.bar.update(self.files, description=self.where)

    def design(self, design) -> None:
        self.kinds = {c.index: c.kind for c in design.claims}

    def tick(self, stage: str, done: float, total: float | None) -> None:
        if stage == "claim":   # a claim starts (run_check.decide)
            index = int(done)
            self.label = f"claim {index} ({escape_text(self.kinds.get(index, '?'))})"
            self.bar.reset(self.inner, total=None, visible=True, description=f"  {self.label}")
            return
        words = {"branch": "branch pieces over the driver range", "deviation": "deviation leaves",
                 "paving": "paving boxes (processed / held)"}.get(stage, stage)
        self.bar.update(self.inner, completed=done, total=total, description=f"  {self.label}: {words}")

    def advance(self) -> None:
        self.bar.update(self.files, advance=1)
        self.bar.update(self.inner, visible=False)


def escape_text(text) -> str:
    from rich.markup import escape

    return escape(printable(text))


@contextlib.contextmanager
def progress(enabled: bool, total: int):
    """Progress bars on stderr when ``enabled``: yields an object with ``file(path)``, ``design(design)``,
    ``advance()`` and ``tick`` (the ``Options.progress`` callback; None when disabled)."""
    if not enabled:
        yield _NoProgress()
        return
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=Console(file=sys.stderr), transient=True) as bar:
        yield _Progress(bar, total)
