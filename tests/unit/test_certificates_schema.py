"""certificates/schema.json documents the format: every valid golden certificate conforms to it,
and structural defects the checker refuses are refused by the schema too.

No schema library is used (none enters the trusted base, and none is needed for the tests):
``validate`` below implements the draft 2020-12 keywords the schema uses.
"""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path

import pytest
from golden_builders import B

from kinecert.certificates.canonical import seal

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = json.loads((ROOT / "certificates" / "schema.json").read_text(encoding="utf-8"))
GOLDEN = ROOT / "tests" / "golden"

_TYPES = {
    "object": lambda v: isinstance(v, dict),
    "array": lambda v: isinstance(v, list),
    "string": lambda v: isinstance(v, str),
    "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "boolean": lambda v: isinstance(v, bool),
    "null": lambda v: v is None,
}
KNOWN = {"$schema", "$id", "$defs", "$ref", "title", "description", "type", "const", "enum",
         "pattern", "properties", "required", "additionalProperties", "items", "prefixItems",
         "minItems", "maxItems", "minimum", "maximum", "oneOf", "anyOf"}


def errors(value, schema, path="$") -> list:
    """Violations of ``schema`` by ``value`` (the subset of draft 2020-12 used by schema.json)."""
    if schema is True:
        return []
    if schema is False:
        return [f"{path}: not allowed"]
    unknown = set(schema) - KNOWN
    assert not unknown, f"validator does not implement {unknown}"
    out = []
    if "$ref" in schema:
        ref = schema["$ref"]
        out += errors(value, SCHEMA if ref == "#" else SCHEMA["$defs"][ref.removeprefix("#/$defs/")], path)
    if "type" in schema and not _TYPES[schema["type"]](value):
        return out + [f"{path}: not of type {schema['type']}"]
    if "const" in schema and value != schema["const"]:
        out.append(f"{path}: not {schema['const']!r}")
    if "enum" in schema and value not in schema["enum"]:
        out.append(f"{path}: not one of {schema['enum']}")
    if "pattern" in schema and isinstance(value, str) and not re.search(schema["pattern"], value):
        out.append(f"{path}: does not match {schema['pattern'][:30]}")
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if "minimum" in schema and value < schema["minimum"]:
            out.append(f"{path}: below {schema['minimum']}")
        if "maximum" in schema and value > schema["maximum"]:
            out.append(f"{path}: above {schema['maximum']}")
    if isinstance(value, dict):
        props = schema.get("properties", {})
        for key in schema.get("required", []):
            if key not in value:
                out.append(f"{path}: missing {key}")
        for key, item in value.items():
            if key in props:
                out += errors(item, props[key], f"{path}.{key}")
            elif "additionalProperties" in schema:
                out += errors(item, schema["additionalProperties"], f"{path}.{key}")
    if isinstance(value, list):
        if len(value) < schema.get("minItems", 0):
            out.append(f"{path}: fewer than {schema['minItems']} items")
        if len(value) > schema.get("maxItems", len(value)):
            out.append(f"{path}: more than {schema['maxItems']} items")
        prefix = schema.get("prefixItems", [])
        for i, item in enumerate(value):
            sub = prefix[i] if i < len(prefix) else schema.get("items", True)
            out += errors(item, sub, f"{path}[{i}]")
    if "anyOf" in schema and all(errors(value, s, path) for s in schema["anyOf"]):
        out.append(f"{path}: matches none of anyOf")
    if "oneOf" in schema:
        matches = sum(not errors(value, s, path) for s in schema["oneOf"])
        if matches != 1:
            out.append(f"{path}: matches {matches} of oneOf")
    return out




def test_schema_declares_draft_2020_12():
    assert SCHEMA["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert SCHEMA["properties"]["format"] == {"const": "kinecert.certificate/1"}


@pytest.mark.parametrize("path", sorted((GOLDEN / "valid").glob("*.json")), ids=lambda p: p.stem)
def test_valid_golden_certificates_conform(path):
    doc = json.loads(path.read_text(encoding="utf-8"))
    assert errors(doc, SCHEMA) == []


@pytest.mark.parametrize("name", ["unknown-kind", "unknown-verdict", "unknown-top-level-field",
                                  "unknown-data-field", "missing-provenance", "decimal-not-rational",
                                  "polynomial-bad-syntax", "identity-bad-operator", "separation-bad-leaf",
                                  "composite-combine-any", "composite-part-not-a-document"])
def test_structurally_invalid_golden_certificates_do_not_conform(name):
    doc = json.loads((GOLDEN / "invalid" / f"{name}.json").read_text(encoding="utf-8"))
    assert errors(doc, SCHEMA) != []


def test_schema_polynomial_pattern_agrees_with_the_parser():
    pattern = SCHEMA["$defs"]["polynomial"]["pattern"]
    for good in ["0", "-x", "x^2*y - 1/3*y + 2", "2*a_1*b^3", "-1/2"]:
        assert re.search(pattern, good), good
    for bad in ["x**2", "2x", "x +", "1.5*x", ""]:
        assert not re.search(pattern, bad), bad


def test_schema_catches_a_bad_tree_node():
    doc = seal(B.paving_sqrt2())
    bad = copy.deepcopy(doc)
    bad["data"]["tree"][0] = ["split", "0", "0"]
    assert errors(doc, SCHEMA) == [] and errors(bad, SCHEMA) != []


def test_schema_follows_composite_parts_recursively():
    doc = seal(B.composite_nested(3))
    assert errors(doc, SCHEMA) == []
    bad = copy.deepcopy(doc)
    bad["data"]["parts"][0]["data"]["parts"][0]["data"]["equals"] = 3
    assert errors(bad, SCHEMA) != []


def test_schema_expression_grammar():
    expression = {"$ref": "#/$defs/expression"}
    for good in ["x + 1", ["+", "x", "y"], ["-", "x"], ["-", "x", ["*", "x", "y"]], ["^", "x", 3]]:
        assert errors(good, expression) == [], good
    for bad in [["/", "x", "y"], ["-", "x", "y", "z"], ["^", "x", 65], ["^", "x"], ["+"], 3]:
        assert errors(bad, expression) != [], bad


def test_every_kind_the_checker_reads_is_in_the_schema():
    from kinecert.certificates.check.reading import KINDS

    assert set(SCHEMA["properties"]["kind"]["enum"]) == set(KINDS)
    assert {entry["properties"]["kind"]["const"] for entry in SCHEMA["oneOf"]} == set(KINDS)
    assert all(kind in SCHEMA["$defs"] for kind in KINDS)


def test_catalog_certificates_of_every_domain_conform():
    """One catalog certificate per design format (linkage, robot, mechanism, morphing) conforms."""
    catalog = ROOT / "certificates" / "catalog"
    names = ["peaucellier.0.straight-line.json", "3rpr-fk.0.forward-kinematics.json", "3rps.0.rank.json",
             "murray2006.0.approximation-error.json", "hoekens-full-turn.1.straight-line.json"]  # last: a chain
    for name in names:
        assert errors(json.loads((catalog / name).read_text(encoding="utf-8")), SCHEMA) == [], name


@pytest.mark.slow
def test_every_catalog_certificate_conforms():
    """All of certificates/catalog (about 14 s: the validator is plain Python)."""
    for path in sorted((ROOT / "certificates" / "catalog").glob("*.json")):
        assert errors(json.loads(path.read_text(encoding="utf-8")), SCHEMA) == [], path.name


def test_a_family_certificate_conforms():
    from kinecert.verify.linkages import family_spec
    from kinecert.verify.linkages.family_catalog import FAMILIES

    family = FAMILIES["peaucellier"]
    doc = family_spec.certificate(family, family_spec.prove(family))
    assert errors(doc, SCHEMA) == []
