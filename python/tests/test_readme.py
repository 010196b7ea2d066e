"""The README's Python section runs as written: every ```python block of it, in order, from the
repository root."""

import os
import re

from conftest import REPO


def python_blocks():
    text = (REPO / "README.md").read_text(encoding="utf-8")
    start = text.index("\n## From Python\n")
    end = text.find("\n## ", start + 1)
    section = text[start : end if end != -1 else len(text)]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


def test_the_readme_has_python_examples():
    assert len(python_blocks()) >= 2


def test_the_readme_python_examples_run(capsys):
    cwd = os.getcwd()
    os.chdir(REPO)
    try:
        for k, code in enumerate(python_blocks()):
            exec(compile(code, f"README.md python block {k}", "exec"), {"__name__": "__readme__"})
    finally:
        os.chdir(cwd)
    out = capsys.readouterr().out
    # what the README says its examples print: a `# ...` comment line after a print
    text = (REPO / "README.md").read_text(encoding="utf-8")
    shown = re.findall(r"^# (max tracking error: .*)$", text, flags=re.M)
    assert "energy drift" in out and shown, out
    for line in shown:
        assert line in out, (line, out)
