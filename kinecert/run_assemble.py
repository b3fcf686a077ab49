"""``kinecert assemble FILE [--plot PNG] [--json]``: every assembly of a linkage at its first driver value.

The assemblies are certified (verify/linkages/assembly.py: each a Krawczyk root of the model, and a
complete branch-and-prune search excludes every other configuration), listed in their documented
order with the positions of the points as outward-rounded enclosures, with the one the file chooses
and why (``assembly = N``, the near positions, or the only one). The file need not choose yet: a file
without a valid choice is still listed, with the reason, which is how one finds the index to write.

Exit status: 0 when the file chooses one assembly; 2 when it does not, or the assemblies cannot be
enumerated (the bars cannot close, a singular assembly, an incomplete search), or the file is bad input.
"""

from __future__ import annotations

import sys
from pathlib import Path

from .output import EXIT_BAD, EXIT_OK, BadInput, emit_json
from .report import printable

DIGITS_TEXT = 9     # significant digits of the enclosures printed as text
DIGITS_JSON = 17    # ... and in JSON


def _load(path: str):
    """The parsed linkage (its assembly not chosen yet) and its enumeration; InputError (in the file)."""
    from kinecert.verify.designfile import read_toml
    from kinecert.verify.errors import DesignError, InputError
    from kinecert.verify.linkages import assembly as asm
    from kinecert.verify.linkages.model import FORMAT, parse_linkage

    doc, _ = read_toml(path)
    try:
        fmt = doc.get("format")
        if fmt != FORMAT:
            raise DesignError(f"assemble needs a {FORMAT} file, got {printable(repr(fmt))[:60]}", field="format")
        _, linkage, _ = parse_linkage(doc, str(path), choose=False)
        return linkage, asm.enumerate_assemblies(linkage)
    except InputError as exc:
        raise exc.in_file(str(path)) from None


def _interval(lo, hi, digits: int) -> dict:
    from kinecert.verify.figures import enclosure

    return enclosure(lo, hi, digits)


def _positions(linkage, conf, digits: int) -> dict:
    return {name: {"x": _interval(*conf.positions[name][0], digits), "y": _interval(*conf.positions[name][1], digits)}
            for name in linkage.points}


def _text_interval(iv: dict) -> str:
    return f"[{iv['lo']}, {iv['hi']}]"


def run_assemble(args) -> int:
    from kinecert.verify.errors import InputError
    from kinecert.verify.linkages import assembly as asm

    path = args.path
    try:
        linkage, found = _load(path)
    except InputError as exc:
        if args.json:
            emit_json({"file": str(path), "error": {"field": exc.field, "message": exc.detail}})
            return EXIT_BAD
        raise BadInput(str(exc)) from None
    choice, choice_error = None, None
    try:
        index, chosen_by, why = asm.choose(linkage, found, linkage.assembly_index)
        choice = {"index": index, "of": found.count, "chosen_by": chosen_by, "why": why}
    except InputError as exc:
        choice_error = {"field": exc.field, "message": exc.detail}
    plot = None
    if args.plot:
        from .plots.assembly import plot_assemblies

        plot_assemblies(linkage, found, None if choice is None else choice["index"], Path(args.plot))
        plot = str(args.plot)
    varying = [n for n in linkage.joints if n in linkage.model.joint_unknowns]
    if args.json:
        emit_json({
            "file": str(path), "format": "kinecert.linkage/1", "name": linkage.name,
            "theta": {"value": str(found.theta0), "unit": found.unit},
            "count": found.count,
            "assemblies": [{"index": k, "chosen": choice is not None and choice["index"] == k,
                            "positions": _positions(linkage, conf, DIGITS_JSON)}
                           for k, conf in enumerate(found.configurations)],
            "chosen": choice, "choice_error": choice_error,
            "degenerate": list(dict.fromkeys(found.degenerate)),
            "groups": [list(g.members) for g in found.groups], "searches": found.solves, "boxes": found.boxes,
            "plot": plot})
        return EXIT_OK if choice is not None else EXIT_BAD
    out = sys.stdout
    n = found.count
    print(printable(f"{path}: {linkage.name}"), file=out)
    print(printable(f"{n} assembl{'y' if n == 1 else 'ies'} at {found.theta_text}, certified: each a Krawczyk "
                    f"root, every other configuration excluded ({found.solves} searches, {found.boxes} boxes; "
                    f"joints solved in groups {', '.join('{' + ', '.join(g.members) + '}' for g in found.groups)})"),
          file=out)
    drv = linkage.driver
    if drv.point in linkage.joints:
        first = found.configurations[0]
        crank = _positions(linkage, first, DIGITS_TEXT)[drv.point]
        print(printable(f"  crank point {drv.point} = {_text_interval(crank['x'])} × {_text_interval(crank['y'])} "
                        "in every assembly"), file=out)
    for k, conf in enumerate(found.configurations):
        pos = _positions(linkage, conf, DIGITS_TEXT)
        mark = "*" if choice is not None and choice["index"] == k else " "
        joints = "  ".join(f"{name} = {_text_interval(pos[name]['x'])} × {_text_interval(pos[name]['y'])}"
                           for name in varying)
        print(printable(f"{mark} [{k}] {joints}"), file=out)
    for family in dict.fromkeys(found.degenerate):
        print(printable(f"  not assemblies (a continuum of configurations): {family}"), file=out)
    if choice is not None:
        print(printable(f"chosen: assembly {choice['index']} of {n} ({choice['why']})"), file=out)
    else:
        print(printable(f"not chosen: {choice_error['field']}: {choice_error['message']}"), file=out)
    if plot:
        print(printable(f"wrote {plot}"), file=out)
    return EXIT_OK if choice is not None else EXIT_BAD
