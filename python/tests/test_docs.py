"""Every ```python example of docs/python.md runs as written (issue #32: the guide covers every
function with a runnable example), each in a fresh namespace, in order, from a temporary folder
in which `examples/` is the repository's (the files the examples write go there)."""

import os
import re
import textwrap

import pytest

from conftest import REPO

GUIDE = REPO / "docs" / "python.md"


def python_blocks():
    text = GUIDE.read_text(encoding="utf-8")
    blocks = re.findall(r"^( *)```python\n(.*?)^\1```", text, flags=re.S | re.M)
    return [textwrap.dedent(code) for _, code in blocks]


def test_the_guide_has_an_example_per_section():
    text = GUIDE.read_text(encoding="utf-8")
    sections = re.findall(r"^### (.+)$", text[: text.index("\n## Errors")], flags=re.M)
    assert len(sections) >= 10, sections
    assert len(python_blocks()) >= len(sections)


@pytest.mark.parametrize("k", range(len(python_blocks())))
def test_the_guide_example_runs(k, tmp_path, monkeypatch, capsys):
    (tmp_path / "examples").symlink_to(REPO / "examples")
    monkeypatch.chdir(tmp_path)
    code = python_blocks()[k]
    exec(compile(code, f"docs/python.md python block {k}", "exec"), {"__name__": "__docs__"})
    capsys.readouterr()


def test_the_guide_names_every_public_function():
    """Every public method of Model and every function and class of the package is named on the
    page (as `name(` or `.name` or `name`)."""
    import armdyn

    text = GUIDE.read_text(encoding="utf-8")
    names = [n for n in dir(armdyn.Model) if not n.startswith("_")]
    names += [n for n in armdyn.__all__ if n != "__version__"]
    missing = [n for n in names if not re.search(rf"\b{re.escape(n)}\b", text)]
    assert not missing, f"not in docs/python.md: {missing}"
