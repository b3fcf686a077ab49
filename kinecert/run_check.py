"""``kinecert check`` and ``kinecert validate``: decide (or only parse) design files.

Each input file is handled on its own: bad input (or an unexpected failure while deciding it) is
reported for that file (exit 2) and the run goes on with the next file. A file's certificates are
written only once every claim of it has been decided, each atomically (write_certificate: a
temporary file in the same folder, then os.replace), so a bad file writes none and an interrupted
run never leaves a partial certificate. Certificate names: :func:`certificate_names`.
"""

from __future__ import annotations

import os
import sys
import traceback
from dataclasses import replace
from pathlib import Path
from typing import Sequence

from kinecert.certificates.canonical import write_certificate
from kinecert.verify.designfile import Design
from kinecert.verify.errors import InputError
from kinecert.verify.verdicts import ClaimResult, Options

from .formats import FORMATS, load_design
from .output import EXIT_BAD, EXIT_MISMATCH, EXIT_OK, design_files, emit_json, relative
from .report import claim_table, plural, printable, progress


def _error_record(path: Path, field: str | None, message: str) -> dict:
    return {"file": str(path), "error": {"field": field, "message": message}}


def _input_error_record(path: Path, exc: InputError) -> dict:
    return _error_record(path, exc.field, exc.detail)


def _unexpected_record(path: Path, exc: Exception) -> dict:
    """An exception that is not an InputError: still this file's failure only (exit 2, the run goes on)."""
    if os.environ.get("KINECERT_DEBUG"):
        traceback.print_exception(exc, file=sys.stderr)
    if isinstance(exc, RecursionError):
        message = "the input is nested too deeply to be processed"
    elif isinstance(exc, MemoryError):
        message = "out of memory while processing this file"
    else:
        detail = str(exc)
        detail = detail if len(detail) <= 200 else detail[:197] + "..."
        message = (f"internal error ({type(exc).__name__}: {detail}); this input could not be checked "
                   "(set KINECERT_DEBUG=1 for the traceback)")
    return _error_record(path, None, message)


def decide(design: Design, options: Options) -> list[ClaimResult]:
    """Every claim of the design, in order. With ``options.progress``, it hears ``("claim", index,
    number of claims)`` before each claim, and the decider runs under ``options.reporting()`` (the
    loops of verify/ tick it: branch pieces, deviation leaves, paving boxes)."""
    decider = FORMATS[design.format].decide
    results = []
    for claim in design.claims:
        if options.progress is not None:
            options.progress("claim", claim.index, len(design.claims))
        with options.reporting():
            results.append(decider(design, claim, options))
    return results


def certificate_names(files: Sequence[Path]) -> list[str]:
    """The name each input's certificates start with: ``DIR/<name>.<claim id>.<kind>.json``.

    Deterministic and unique within one run (compared ignoring case, as some file systems do):
    <name> is the file's stem (``x`` for ``a/x.toml``); when several inputs share a stem, each of
    them is named after as many of its parent folders (of its absolute path) as tell them apart
    (one when none does), joined by ``~`` (``a/x.toml`` -> ``a~x``, ``b/x.toml`` -> ``b~x``, ``p/a/x.toml`` and
    ``q/a/x.toml`` -> ``p~a~x`` and ``q~a~x``); a name that is still taken (the same file given
    twice, or an input whose stem is already that name) gets the suffix ``~2``, ``~3``, ... in input
    order.
    """
    stems = [f.stem for f in files]
    parents = [Path(os.path.abspath(f)).parent.parts[1:][::-1] for f in files]  # nearest folder first
    groups: dict[str, list[int]] = {}
    for i, stem in enumerate(stems):
        groups.setdefault(stem.casefold(), []).append(i)
    names = list(stems)
    for members in groups.values():
        if len(members) < 2:
            continue
        def folded(k: int) -> dict[int, str]:
            return {i: "~".join([*reversed(parents[i][:k]), stems[i]]) for i in members}

        deepest = max(len(parents[i]) for i in members)
        depth = next((k for k in range(1, deepest + 1)
                      if len({c.casefold() for c in folded(k).values()}) == len(members)), 1)
        for i, name in folded(depth).items():
            names[i] = name
    taken: set[str] = set()
    unique = []
    for name in names:
        final, n = name, 1
        while final.casefold() in taken:
            n += 1
            final = f"{name}~{n}"
        taken.add(final.casefold())
        unique.append(final)
    return unique


def _write_certificates(results: list[ClaimResult], out_dir: Path, name: str) -> dict[int, str]:
    """Write every certificate of one file (after all its claims were decided); their paths by claim index.

    All or none: if one cannot be written, those of the same file written before it are removed.
    """
    written: dict[int, Path] = {}
    try:
        for result in results:
            if result.certificate is not None:
                out_dir.mkdir(parents=True, exist_ok=True)
                target = out_dir / f"{name}.{result.index}.{result.kind}.json"
                write_certificate(_inputs_relative_to(result.certificate, out_dir), target)
                written[result.index] = target
    except BaseException:
        for target in written.values():
            try:
                target.unlink()
            except OSError:
                pass
        raise
    return {index: relative(target) for index, target in written.items()}


def _inputs_relative_to(doc: dict, out_dir: Path) -> dict:
    """The certificate with its design file named relative to the certificate's folder (provenance.inputs
    and provenance.source.file), so that moving the folder of designs and certificates together keeps
    the name valid. Provenance is not part of what the checker verifies."""
    prov = dict(doc["provenance"])

    def moved(path: str) -> str:
        return Path(os.path.relpath(os.path.abspath(path), os.path.abspath(out_dir))).as_posix()

    prov["inputs"] = {moved(path): digest for path, digest in prov["inputs"].items()}
    if isinstance(prov.get("source"), dict):
        prov["source"] = dict(prov["source"], file=moved(prov["source"]["file"]))
    return dict(doc, provenance=prov)


def run_check(args) -> int:
    files = design_files(args.paths)
    names = certificate_names(files)
    # the command line's budgets (else the defaults) are caps: Options.for_claim gives each claim the
    # smaller of its own budget and these
    default = Options()
    options = Options(args.seconds or default.seconds, args.max_boxes or default.max_boxes,
                      args.max_prec or default.max_prec)
    out_dir = Path(args.out)
    bad = mismatch = False
    rows = []
    show_progress = not args.json and not args.quiet and sys.stderr.isatty()
    with progress(show_progress, len(files)) as bar:
        if bar.tick is not None:   # progress within a claim (branch pieces, deviation leaves, paving boxes)
            options = replace(options, progress=bar.tick)
        for path, name in zip(files, names):
            record = None
            bar.file(path)
            try:
                design = load_design(relative(path))  # certificates name inputs relative to the cwd
                bar.design(design)
                results = decide(design, options)
            except InputError as exc:
                record = _input_error_record(path, exc)
            except Exception as exc:  # noqa: BLE001 -- one file's failure must not end the run
                record = _unexpected_record(path, exc)
            else:
                try:
                    certificates = _write_certificates(results, out_dir, name)
                except OSError as exc:  # the certificate folder or a file in it cannot be written
                    where = exc.filename if exc.filename else out_dir
                    record = _error_record(path, None, f"cannot write the certificate: {where}: "
                                                       f"{exc.strerror or exc}")
                except Exception as exc:  # noqa: BLE001
                    record = _unexpected_record(path, exc)
            if record is not None:
                bad = True
                rows.append((path, None, record))
                if args.json:
                    emit_json(record)
                bar.advance()
                continue
            claims = []
            for result in results:
                mismatch |= not result.as_expected
                claims.append({"id": result.index, "kind": result.kind, "verdict": result.verdict.value,
                               "expect": result.expect.value, "reason": result.reason,
                               "figures": result.figures, "certificate": certificates.get(result.index)})
            record = {"file": str(path), "format": design.format, "name": design.name, "claims": claims}
            rows.append((path, design, record))
            if args.json:
                emit_json(record)
            bar.advance()
    if not args.json:
        claim_table(rows, out_dir)
    return EXIT_BAD if bad else EXIT_MISMATCH if mismatch else EXIT_OK


def run_validate(args) -> int:
    files = design_files(args.paths)
    bad = False
    for path in files:
        try:
            design = load_design(path)
        except InputError as exc:
            record = _input_error_record(path, exc)
        except Exception as exc:  # noqa: BLE001 -- one file's failure must not end the run
            record = _unexpected_record(path, exc)
        else:
            record = None
        if record is not None:
            bad = True
            if args.json:
                emit_json(record)
            else:
                err = record["error"]
                where = f"{err['field']}: " if err["field"] else ""
                print(printable(f"{path}: {where}{err['message']}"), file=sys.stdout)
            continue
        if args.json:
            emit_json({"file": str(path), "format": design.format, "name": design.name,
                       "claims": [{"id": c.index, "kind": c.kind, "expect": c.expect.value} for c in design.claims]})
        else:
            print(printable(f"{path}: ok ({design.format}, {plural(len(design.claims), 'claim')})"))
    return EXIT_BAD if bad else EXIT_OK
