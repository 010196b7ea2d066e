#!/usr/bin/env python3
"""Lists import loops between the library's source files (issue #12's check).

A file "names" another when it mentions `crate::a::b` (or `super::x` resolved to a sibling); the
target file is the longest module path that exists. Test modules (from `#[cfg(test)]` to the end
of the file, and files named tests.rs) are left out. Prints each loop and exits 1 if there is one.

    python3 scripts/import_loops.py [crates/armdyn/src]
"""
import os
import re
import sys

root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "crates", "armdyn", "src")
root = os.path.normpath(root)

def module_of(path):
    rel = os.path.relpath(path, root)[:-3].split(os.sep)
    if rel[-1] in ("mod", "lib"):
        rel = rel[:-1]
    return tuple(rel)

files = {}
for d, _, names in os.walk(root):
    for n in names:
        if n.endswith(".rs") and n != "tests.rs":
            p = os.path.join(d, n)
            files[module_of(p)] = p

def resolve(parts):
    for k in range(len(parts), 0, -1):
        if tuple(parts[:k]) in files:
            return tuple(parts[:k])
    return None

edges = {m: set() for m in files}
for m, p in files.items():
    text = open(p, encoding="utf-8").read()
    cut = text.find("#[cfg(test)]")
    if cut >= 0:
        text = text[:cut]
    text = re.sub(r"//[^\n]*", "", text)
    for path in re.findall(r"\bcrate((?:::\w+)+)", text):
        t = resolve(path.strip(":").split("::"))
        if t is not None and t != m and t != ():
            edges[m].add(t)
    base = m if os.path.basename(p) in ("mod.rs", "lib.rs") else m[:-1]
    for path in re.findall(r"\bsuper((?:::\w+)+)", text):
        parent = base[:-1] if os.path.basename(p) in ("mod.rs",) else base
        t = resolve(list(parent) + path.strip(":").split("::"))
        if t is not None and t != m and t != ():
            edges[m].add(t)

# Strongly connected components (Tarjan).
index, low, stack, on, sccs, counter = {}, {}, [], set(), [], [0]
def visit(v):
    index[v] = low[v] = counter[0]; counter[0] += 1
    stack.append(v); on.add(v)
    for w in edges[v]:
        if w not in index:
            visit(w); low[v] = min(low[v], low[w])
        elif w in on:
            low[v] = min(low[v], index[w])
    if low[v] == index[v]:
        comp = []
        while True:
            w = stack.pop(); on.discard(w); comp.append(w)
            if w == v:
                break
        if len(comp) > 1:
            sccs.append(comp)
sys.setrecursionlimit(10000)
for v in sorted(files):
    if v not in index:
        visit(v)
for comp in sccs:
    names = sorted("::".join(c) for c in comp)
    print("loop:", " <-> ".join(names))
    for c in sorted(comp):
        print("   ", "::".join(c), "->", ", ".join(sorted("::".join(t) for t in edges[c] if t in comp)))
sys.exit(1 if sccs else 0)
