"""search/campaign.py and search/spec.py: chunks, local workers, JSON-lines results, resume, bad input."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from kinecert.search.campaign import Campaign
from kinecert.search.spec import load_spec, parse_spec
from kinecert.verify.errors import InputError

ROOT = Path(__file__).resolve().parents[2]
PLANTED = ROOT / "examples" / "synthesis" / "planted-fourbar.synthesis"


def small_spec():
    return dataclasses.replace(load_spec(PLANTED), chunk=16)


def records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


@pytest.fixture(scope="module")
def one_worker(tmp_path_factory):
    out = tmp_path_factory.mktemp("one") / "r.jsonl"
    c = Campaign(small_spec(), out, starts=32)
    summary = c.run(workers=1)
    return c, summary, out


def test_a_campaign_streams_header_chunks_and_one_verdict_per_design(one_worker):
    c, summary, out = one_worker
    recs = records(out)
    assert recs[0]["type"] == "header" and recs[0]["spec"]["points"][0] == ["43241/200000", "3166409/1000000"]
    chunks = [r for r in recs if r["type"] == "chunk"]
    assert sorted(r["chunk"] for r in chunks) == [0, 1] and sum(r["starts"] for r in chunks) == 32
    designs = [r for r in recs if r["type"] == "design"]
    assert len(designs) == summary["designs"] == len(c.designs) > 0
    assert sum(summary["verdicts"].values()) == summary["designs"]
    assert summary["designs"] == 3 * summary["cognate_classes"]     # each design comes with its two cognates
    for r in designs:
        assert r["verdict"] in ("CERTIFIED_DESIGN", "UNDECIDED")
        if r["verdict"] == "CERTIFIED_DESIGN":
            assert Path(r["certificate"]).is_file()


def test_one_and_two_workers_give_the_same_designs_and_verdicts(one_worker, tmp_path):
    c1, s1, _ = one_worker
    c2 = Campaign(small_spec(), tmp_path / "r2.jsonl", starts=32)
    s2 = c2.run(workers=2)
    assert c2.designs_with_verdicts() == c1.designs_with_verdicts()
    assert {k: s2[k] for k in ("designs", "cognate_classes", "verdicts", "lm")} == \
           {k: s1[k] for k in ("designs", "cognate_classes", "verdicts", "lm")}
    a = {r["chunk"]: r for r in records(tmp_path / "r2.jsonl") if r["type"] == "chunk"}
    b = {r["chunk"]: r for r in records(one_worker[2]) if r["type"] == "chunk"}
    assert a == b                                        # chunk results are bit-identical


def test_a_killed_run_resumes_from_its_file_without_redoing_chunks(one_worker, tmp_path):
    c1, s1, out1 = one_worker
    lines = out1.read_text().splitlines()
    cut = [lines[0]] + [ln for ln in lines if json.loads(ln)["type"] == "chunk"][:1]
    out = tmp_path / "cut.jsonl"
    out.write_text("\n".join(cut) + "\n" + lines[-1][:40])          # the last line cut short
    c = Campaign(small_spec(), out, starts=32)
    s = c.run(workers=1)
    assert c.designs_with_verdicts() == c1.designs_with_verdicts()
    chunks = [r["chunk"] for r in records_tolerant(out) if r["type"] == "chunk"]
    assert sorted(chunks) == [0, 1]                                  # chunk 0 not run again
    assert s["verdicts"] == s1["verdicts"]


def records_tolerant(path: Path) -> list[dict]:
    out = []
    for line in path.read_text().splitlines():
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            pass
    return out


def test_resuming_another_search_is_bad_input(one_worker):
    _, _, out = one_worker
    other = dataclasses.replace(small_spec(), seed=5)
    with pytest.raises(InputError, match="another synthesis file"):
        Campaign(other, out, starts=32).run()
    with pytest.raises(InputError, match="starts"):
        Campaign(small_spec(), out, starts=40).run()


GOOD = {"format": "kinecert.synthesis/1", "linkage": "four-bar", "points": [[0, 0], [1, 0], [2, "1/2"]]}


@pytest.mark.parametrize("change, field, value", [
    ({"linkage": "ten-bar"}, "linkage", "ten-bar"),
    ({"points": [[0, 0], [1, "x"]]}, "points[1][1]", "x"),
    ({"points": [[0, 0]]}, "points", "1"),
    ({"points": [[0, 0], [0, 0]]}, "points[1]", "points[0]"),
    ({"starts": 0}, "starts", "0"),
    ({"seed": -1}, "seed", "-1"),
    ({"bounds": {"region": [[1, 0], [0, 1]]}}, "bounds.region[0]", "[1, 0]"),
    ({"bounds": {"max_length": "-2"}}, "bounds.max_length", "-2"),
    ({"bounds": {"colour": 1}}, "bounds.colour", "allowed"),
    ({"tolerance": 0}, "tolerance", "0"),
    ({"iterations": 0}, "iterations", "0"),
    ({"iterations": "many"}, "iterations", "many"),
    ({"iterations": 10 ** 6}, "iterations", "1000000"),
    ({"format": "kinecert.linkage/1"}, "format", "kinecert.linkage/1"),
])
def test_bad_synthesis_input_names_the_field_and_the_value(change, field, value):
    with pytest.raises(InputError) as err:
        parse_spec({**GOOD, **change}, "s.toml")
    assert err.value.field == field and value in str(err.value)


def test_the_example_synthesis_file_loads():
    spec = load_spec(PLANTED)
    assert spec.npoints == 9 and spec.linkage == "four-bar" and spec.starts == 2000
    assert spec.to_dict() == type(spec).from_dict(spec.to_dict()).to_dict()


def test_iterations_default_to_160_and_reach_the_workers_and_the_header(tmp_path):
    spec = parse_spec(GOOD, "s.toml")
    assert spec.iterations == 160
    spec = parse_spec({**GOOD, "iterations": 300}, "s.toml")
    assert spec.iterations == 300 and type(spec).from_dict(spec.to_dict()) == spec
    c = Campaign(spec, tmp_path / "r.jsonl", starts=1)
    assert c.header()["spec"]["iterations"] == 300


def test_a_results_file_from_before_the_iterations_field_resumes(one_worker, tmp_path):
    """Its header's spec has no "iterations": read as the default (160), the same search."""
    _, _, out = one_worker
    lines = out.read_text().splitlines()
    head = json.loads(lines[0])
    assert head["spec"].pop("iterations") == 160
    old = tmp_path / "old.jsonl"
    old.write_text("\n".join([json.dumps(head, sort_keys=True), *lines[1:]]) + "\n")
    c = Campaign(small_spec(), old, starts=32)
    c.run(workers=1)
    assert old.read_text().splitlines()[1:] == lines[1:]        # nothing rerun
