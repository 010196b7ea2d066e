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
    assert "shoulder_pan_joint (1001, 6) energy drift" in out
    # an output the README shows as a comment right after its print line is what it prints
    shown = [
        line.removeprefix("# ")
        for code in python_blocks()
        for before, line in zip(code.splitlines(), code.splitlines()[1:])
        if before.lstrip().startswith("print(") and line.startswith("# ")
    ]
    assert shown, "the README shows the output of a print"
    for line in shown:
        assert line in out, f"the README shows {line!r}, the example printed {out!r}"
