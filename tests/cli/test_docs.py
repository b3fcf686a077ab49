"""Every example in docs/ runs as it says: the TOML design files of docs/*.md get the verdicts their
claims expect (or are refused naming the field they say; fragments must be valid TOML), docs/cli.md's `kinecert ...` commands exit
with the status of their `# exit N` comment, and its JSON examples have the shape of the real output.
The README links the docs, and nothing in the repository refers to files outside it."""

from __future__ import annotations

import json
import os
import re
import shlex
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import kinecert
from kinecert.verify.arith.numbers import parse_number
from kinecert.verify.errors import InputError

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
BLOCK = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)


def blocks(name: str, language: str) -> list[str]:
    return [body for lang, body in BLOCK.findall((DOCS / name).read_text(encoding="utf-8")) if lang == language]


def _id(text: str) -> str:
    m = re.search(r'^name = "(.*)"', text, re.M) or re.search(r"^# (.*)", text, re.M)
    return m.group(1)[:40] if m else text[:20]


FORMAT_EXAMPLES = [b for doc in ["formats.md"] + sorted(p.name for p in DOCS.glob("*.md") if p.name != "formats.md")
                   for b in blocks(doc, "toml")]
COMMANDS = [(line, int(code)) for body in blocks("cli.md", "sh") for line, code in
            re.findall(r"^(kinecert .*?)\s+# exit (\d+)\s*$", body, re.M)]


def test_the_docs_have_examples():
    assert len(FORMAT_EXAMPLES) >= 8 and len(COMMANDS) >= 10
    for body in blocks("cli.md", "sh"):   # every command in a sh block states its exit status
        for line in body.splitlines():
            if line.startswith("kinecert "):
                assert re.search(r"# exit \d+\s*$", line), line


@pytest.mark.parametrize("text", FORMAT_EXAMPLES, ids=[_id(t) for t in FORMAT_EXAMPLES])
def test_format_examples(text):
    first = text.splitlines()[0]
    bad = re.match(r"# bad input: (\S+)", first)
    if bad:
        with pytest.raises(InputError) as err:
            kinecert.load(text)
        assert err.value.field == bad.group(1)
        return
    if "format =" not in text:   # a fragment: valid TOML; "every value below is the number X" is checked
        doc = tomllib.loads(text, parse_float=__import__("decimal").Decimal)
        same = re.search(r"every value below is the number (\S+)", first)
        if same:
            target = parse_number(same.group(1), "doc")
            assert all(parse_number(v, k) == target for k, v in doc.items()), doc
        return
    report = kinecert.check(text)
    assert report.claims
    for claim in report.claims:
        assert claim.verdict == claim.expect, (claim.index, claim.verdict, claim.reason)


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    """A folder holding the repository's examples/, where the commands of docs/cli.md run in order."""
    work = tmp_path_factory.mktemp("docs")
    (work / "examples").symlink_to(ROOT / "examples", target_is_directory=True)
    return work


def _kinecert(args: list[str], cwd: Path):
    env = {k: v for k, v in os.environ.items() if k != "COLUMNS"}
    return subprocess.run([sys.executable, "-m", "kinecert", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600, env=env)


@pytest.mark.parametrize("command, code", COMMANDS, ids=[c for c, _ in COMMANDS])
def test_cli_commands(workspace, command, code):
    proc = _kinecert(shlex.split(command)[1:], workspace)
    assert proc.returncode == code, (command, proc.stdout[-2000:], proc.stderr[-2000:])


def _keys(example, live, where="") -> None:
    """Every key of the documented example exists in the live output, recursively (lists: first items)."""
    if isinstance(example, dict):
        assert isinstance(live, dict), where
        for key, value in example.items():
            assert key in live, f"{where}.{key}"
            _keys(value, live[key], f"{where}.{key}")
    elif isinstance(example, list) and example and live:
        _keys(example[0], live[0], f"{where}[0]")


def test_cli_json_examples_have_the_real_shape(tmp_path):
    check_doc, recheck_doc = (json.loads(b) for b in blocks("cli.md", "json"))
    (tmp_path / "examples").symlink_to(ROOT / "examples", target_is_directory=True)
    check = _kinecert(["check", check_doc["file"], "--json"], tmp_path)
    assert check.returncode == 0, check.stderr
    live = json.loads(check.stdout)
    _keys(check_doc, live)
    assert set(live) == set(check_doc) and set(live["claims"][0]) == set(check_doc["claims"][0])
    assert [c["verdict"] for c in live["claims"]] == [c["verdict"] for c in check_doc["claims"]]
    assert live["claims"][0]["certificate"] == check_doc["claims"][0]["certificate"]
    recheck = _kinecert(["recheck", recheck_doc["file"], "--json"], tmp_path)
    assert recheck.returncode == 0, recheck.stdout
    live = json.loads(recheck.stdout)
    assert set(live) == set(recheck_doc)
    _keys(recheck_doc, live)
    assert live["claim"] == recheck_doc["claim"] and live["verdict"] == recheck_doc["verdict"]


def test_the_readme_links_the_docs():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    for doc in ("docs/formats.md", "docs/cli.md", "docs/certificates.md"):
        assert f"]({doc})" in readme, doc
        assert (ROOT / doc).is_file()


OUTSIDE = ("../" + "shared", "DESIGN" + ".md", "STYLE" + ".md")   # (split: this file does not name them itself)
def test_nothing_refers_to_files_outside_the_repository():
    """No tracked text file names the shared design notes outside the repository (their folder, or the
    design or style note by name)."""
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    bad = []
    for name in files:
        path = ROOT / name
        if path.suffix not in {".md", ".py", ".toml", ".txt", ".json", ".cfg", ".yml", ".yaml"} or \
                not path.is_file() or path.stat().st_size > 2_000_000:
            continue
        text = path.read_text(encoding="utf-8", errors="replace")
        if any(o in text for o in OUTSIDE):
            bad.append(name)
    assert bad == [], bad
