"""The package under test is the installed one, and the source tree cannot shadow it.

The Python sources live in python/python/armdyn (maturin's `python-source`), so neither the
repository root nor python/ has an `armdyn` folder that `python -m pytest` (which puts the current
directory on sys.path) could import instead of the installed package.
"""

import bisect
import os
import platform
import re
import shutil
import subprocess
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


# Instructions beyond baseline x86-64 (SSE2), in objdump's AT&T spelling: SSE3, SSSE3, SSE4.1,
# SSE4.2, POPCNT, LZCNT, BMI1, BMI2, MOVBE. Every AVX, AVX2, FMA and AVX-512 instruction is VEX- or
# EVEX-encoded, which objdump spells with a leading `v` (vfmadd231pd, vmovapd, vpcmpeqb, ...), and
# the 256- and 512-bit registers and AVX-512's mask registers are named as operands. `tzcnt` is not
# listed: LLVM emits it for baseline x86-64 too, because its encoding (rep bsf) runs as `bsf` on a
# CPU without BMI1, with the same result for a non-zero operand.
BEYOND_SSE2 = (
    "addsubpd addsubps haddpd haddps hsubpd hsubps lddqu movddup movshdup movsldup "
    "pshufb palignr phaddw phaddd phaddsw phsubw phsubd phsubsw pabsb pabsw pabsd psignb psignw psignd "
    "pmulhrsw pmaddubsw "
    "blendpd blendps blendvpd blendvps pblendw pblendvb roundsd roundss roundpd roundps dppd dpps "
    "insertps extractps pextrb pextrd pextrq pinsrb pinsrd pinsrq pmuldq pmulld pminsb pminsd pminuw "
    "pminud pmaxsb pmaxsd pmaxuw pmaxud ptest pcmpeqq pcmpgtq packusdw mpsadbw phminposuw movntdqa "
    "pmovsxbw pmovsxbd pmovsxbq pmovsxwd pmovsxwq pmovsxdq pmovzxbw pmovzxbd pmovzxbq pmovzxwd "
    "pmovzxwq pmovzxdq pcmpestri pcmpestrm pcmpistri pcmpistrm crc32b crc32w crc32l crc32q "
    "popcnt lzcnt andn bextr blsi blsmsk blsr bzhi mulx pdep pext rorx sarx shlx shrx movbe"
).split()
OFFENDING = re.compile(
    r"^ *([0-9a-f]+):\t(?:(?:rep|repz|repnz|lock|notrack|bnd|data16|cs|ds|es|fs|gs|ss) )*"
    r"((?:v(?!err\b|erw\b)[a-z0-9]+|" + "|".join(BEYOND_SSE2) + r")[a-z]?\b.*"
    r"|[a-z0-9]+ .*%(?:[yz]mm[0-9]|k[0-7]\b).*)$",
    re.M,
)
SYMBOL = re.compile(r"^[0-9a-f]+ <(.+)>:$", re.M)
# Functions compiled for a wider CPU with #[target_feature] in the dependencies that choose them
# at run time, after asking the CPU (is_x86_feature_detected!), and name the feature in their
# name: matrixmultiply's dgemm kernels and packing (nalgebra's matrix products), memchr's AVX2
# searches. Nothing of armdyn's own is among them.
RUNTIME_DISPATCHED = re.compile(r"^(?:matrixmultiply|memchr)::(?:\w+::)*\w*(?:avx|fma)\w*$")


def test_the_extension_uses_no_instruction_beyond_baseline_x86_64():
    """The wheel runs on every x86-64 CPU (issue #32): the extension is built for baseline x86-64
    (pyproject.toml's `config`, whatever CPU builds it), so no instruction in it needs AVX, FMA,
    AVX-512 or anything past SSE2, apart from the dependencies' functions that are called only on
    a CPU that has the feature. A build for the building machine's CPU (`target-cpu=native`) puts
    AVX2/FMA/AVX-512 into armdyn's kernels and fails here, naming the first such instruction."""
    if platform.machine() not in ("x86_64", "AMD64"):
        pytest.skip(f"the check disassembles x86-64 code, not {platform.machine()}")
    objdump = shutil.which("objdump")
    if objdump is None:
        pytest.skip("objdump (GNU binutils) is not installed: cannot disassemble the extension")
    native = Path(armdyn._armdyn.__file__)
    text = subprocess.run(
        [objdump, "-d", "-C", "--no-show-raw-insn", str(native)], capture_output=True, text=True, check=True
    ).stdout
    symbols = [(m.start(), m.group(1)) for m in SYMBOL.finditer(text)]
    assert any(name.startswith("armdyn::") for _, name in symbols), (
        f"{native} has no symbol table (stripped?): the check needs the function names, which "
        "pyproject.toml's `rustc-args` (strip=debuginfo, not strip=symbols) keeps"
    )
    starts = [start for start, _ in symbols]
    offending = {}
    for m in OFFENDING.finditer(text):
        k = bisect.bisect_right(starts, m.start()) - 1
        name = symbols[k][1] if k >= 0 else "?"
        if RUNTIME_DISPATCHED.match(name):
            continue
        offending.setdefault(name, (m.group(1), m.group(2).split()[0], " ".join(m.group(2).split()), 0))
        address, mnemonic, line, count = offending[name]
        offending[name] = (address, mnemonic, line, count + 1)
    if offending:
        first = min(offending.items(), key=lambda item: int(item[1][0], 16))
        name, (address, _, line, _) = first
        worst = sorted(offending.items(), key=lambda item: -item[1][3])[:8]
        listing = "\n".join(f"  {count:6d}  {name[:110]}  (first: {mnemonic})" for name, (_, mnemonic, _, count) in worst)
        pytest.fail(
            f"{native.name} is not for every x86-64 CPU: {sum(v[3] for v in offending.values())} "
            f"instructions beyond SSE2 in {len(offending)} functions; the first, at {address} in "
            f"{name}: `{line}`.\nThe most:\n{listing}\n(Built with target-cpu=native or RUSTFLAGS? "
            "pip wheel ./python without RUSTFLAGS builds for baseline x86-64.)",
            pytrace=False,
        )
