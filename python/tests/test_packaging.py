"""The package under test is the installed one, and the source tree cannot shadow it.

The Python sources live in python/python/armdyn (maturin's `python-source`), so neither the
repository root nor python/ has an `armdyn` folder that `python -m pytest` (which puts the current
directory on sys.path) could import instead of the installed package.
"""

import os
import sys
from pathlib import Path

import pytest

import armdyn
from conftest import REPO


def test_no_armdyn_folder_where_pytest_puts_the_current_directory():
    for folder in [REPO, REPO / "python", REPO / "python" / "tests"]:
        assert not (folder / "armdyn").exists(), folder


def test_the_native_module_is_beside_the_package():
    native = Path(armdyn._armdyn.__file__)
    assert native.parent == Path(armdyn.__file__).parent
    assert native.name.startswith("_armdyn.") and ".abi3." in native.name


def test_the_installed_package_is_the_one_imported():
    """In CI (.ci/run sets ARMDYN_EXPECT_INSTALLED): the wheel's files in the venv, not the
    repository's (a development install, `maturin develop`, imports the repository's)."""
    if not os.environ.get("ARMDYN_EXPECT_INSTALLED"):
        pytest.skip("a development install (ARMDYN_EXPECT_INSTALLED is not set)")
    package = Path(armdyn.__file__).resolve()
    assert Path(sys.prefix).resolve() in package.parents, package
    assert (REPO / "python").resolve() not in package.parents, package


def test_no_module_of_the_bindings_imports_another_in_a_circle():
    """python/src: the modules that each module names (`crate::name`), and no cycle among them."""
    import re

    src = REPO / "python" / "src"
    names = {p.stem for p in src.glob("*.rs")} - {"lib"}
    uses = {}
    for name in names:
        text = (src / f"{name}.rs").read_text(encoding="utf-8")
        text = "\n".join(line for line in text.splitlines() if not line.lstrip().startswith("//"))
        uses[name] = set(re.findall(r"crate::(\w+)", text)) & names - {name}

    def cycle_from(start, node, path):
        for nxt in sorted(uses[node]):
            if nxt == start:
                return path + [nxt]
            if nxt not in path:
                found = cycle_from(start, nxt, path + [nxt])
                if found:
                    return found
        return None

    cycles = [c for c in (cycle_from(n, n, [n]) for n in sorted(names)) if c]
    assert not cycles, f"import circles in python/src: {cycles}"
    assert uses["call"] <= {"errors"} and "model" not in uses["lagrange"]
