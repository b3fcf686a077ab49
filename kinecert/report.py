"""Human-readable output of the command line: the verdict table and the progress bar (rich).

Every text that comes from an input (a design file, a certificate, a file name) is passed through
:func:`printable` before it is printed, and put in rich cells as plain ``Text`` (never as markup), so
that no input can add lines, colours or terminal commands to what the command line prints.
"""

from __future__ import annotations

import contextlib
import sys

_SHORT_ESCAPES = {"\\": "\\\\", "\n": "\\n", "\r": "\\r", "\t": "\\t"}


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


def cell(text):
    """A table cell (rich ``Text``) showing ``text`` literally: escaped by :func:`printable`, never read as markup."""
    from rich.text import Text

    return Text(printable(text))


def _summary(claim: dict) -> str:
    figures = claim.get("figures") or {}
    if claim["reason"]:
        return claim["reason"]
    if "count" in figures:
        return f"{figures['count']} poses, {figures.get('boxes', '?')} boxes, {figures.get('seconds', '?')} s"
    if "branch_range_covered" in figures:   # a straight-line claim
        line = figures.get("line") or {}
        text = f"line ({line.get('a')}) x + ({line.get('b')}) y + ({line.get('c')}) = 0" if line else "no line"
        if line.get("inferred") or line.get("fitted"):
            text += " (inferred)" if line.get("inferred") else " (fitted)"
        method = figures.get("exact_method")
        dev = figures.get("max_deviation")
        if method == "tower-norm":
            text += "; exact (tower norm)"
        elif dev:
            text += f"; max distance in [{dev['lo']}, {dev['hi'] if dev['hi'] is not None else '…'}]"
        return f"{text}; {figures.get('branch_pieces', '?')} branch pieces"
    return ", ".join(f"{k}={v}" for k, v in figures.items() if isinstance(v, (int, str)))[:80]


def claim_table(rows) -> None:
    """Print one row per claim (and one per bad file) on stdout."""
    from rich.console import Console
    from rich.table import Table

    # on a terminal, its width; otherwise (a pipe, a log) wide enough for paths not to wrap
    console = Console(file=sys.stdout, soft_wrap=False, width=None if sys.stdout.isatty() else 180)
    table = Table(title="kinecert check", show_lines=False)
    for col in ("file", "claim", "kind", "verdict", "expected", "details", "certificate"):
        table.add_column(col, overflow="fold")
    for path, design, record in rows:
        if design is None:
            err = record["error"]
            detail = f"{err['field']}: {err['message']}" if err["field"] else err["message"]
            table.add_row(cell(path), "-", "-", "[bold red]BAD INPUT[/]", "-", cell(detail), "-")
            continue
        for claim in record["claims"]:
            verdict = claim["verdict"]
            colour = {"PROVED": "green", "REFUTED": "yellow", "UNDECIDED": "magenta"}[verdict]
            mark = "" if verdict == claim["expect"] else " [bold red](unexpected)[/]"
            table.add_row(cell(path), cell(claim["id"]), cell(claim["kind"]), f"[{colour}]{verdict}[/]{mark}",
                          cell(claim["expect"]), cell(_summary(claim)), cell(claim["certificate"] or "-"))
    console.print(table)


@contextlib.contextmanager
def progress(enabled: bool, total: int):
    """A progress bar on stderr when ``enabled``; yields ``advance(path)``."""
    if not enabled:
        yield lambda path: None
        return
    from rich.console import Console
    from rich.markup import escape
    from rich.progress import Progress

    with Progress(console=Console(file=sys.stderr), transient=True) as bar:
        task = bar.add_task("checking", total=total)
        yield lambda path: bar.update(task, advance=1, description=escape(printable(path)))
