"""Timing of armdyn's Python package beside Pinocchio's Python bindings (a benchmark, not a test).

    python python/bench.py [--states 20000] [--singles 2000] [--repeats 15] [--robots ur5 panda]

For each robot (the built-in, and Pinocchio on the same URDF from crates/armdyn/robots/) and each
of M(q), inverse and forward dynamics without friction (armdyn: `crba`, `rnea`, `aba`;
Pinocchio: crba, rnea, aba), it times

- single calls (µs per call), a Python loop of one call per state over `--singles` distinct
  states, written as users write it, the same way for both libraries:
  `plain`   `for x, y, z in zip(Q, V, A): f(x, y, z)` (the rows as 1-D views, the function and
            Pinocchio's model and data in locals: see `lean_loop`);
  `keyword` the same loop calling armdyn's quantity-named alias with the keyword
            (`m.inverse_dynamics(x, y, z, friction="none")`, `m.forward_dynamics(...)`,
            `m.mass_matrix(x)`), against Pinocchio's plain loop;
  `rows`    `for k in range(n): f(Q[k], V[k], A[k])` on a Fortran-ordered batch (rows strided,
            not C-contiguous), with the keyword for armdyn; the same indexing for Pinocchio;
- batches: one armdyn call on `--states` states (µs per state), against Pinocchio's only way,
  a Python loop of single calls over the same states (µs per call; the target ratio is ≤ 0.1);
  once returning a fresh array, once writing into a preallocated one (`out=`, as a loop that
  evaluates batch after batch would: no fresh pages for the kernel to fault in and zero).

Each cell is the fastest of `--repeats` runs, interleaved over all cells (the two batch cells
of a function in alternating order). Inputs are seeded: q uniform within the limits,
q̇, q̈ ~ N(0, 1), τ ~ N(0, 10²). Pinocchio is timed when `import pinocchio` works (pip `pin`).
The batch uses every core (set RAYON_NUM_THREADS to change that). Pinocchio's crba fills one
triangle of M, armdyn's the full matrix.
"""

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

import armdyn

ROBOTS = Path(__file__).resolve().parent.parent / "crates" / "armdyn" / "robots"
URDF = {"ur5": "ur5_robot.urdf", "panda": "panda_fixed_fingers.urdf", "kinova": "kinova.urdf"}

try:
    import pinocchio as pin
except ImportError:  # the comparison is optional
    pin = None


def states(m, n, seed):
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(m.lower_limits), m.lower_limits, -np.pi)
    hi = np.where(np.isfinite(m.upper_limits), m.upper_limits, np.pi)
    q = rng.uniform(lo, hi, size=(n, m.nv))
    return q, rng.normal(size=(n, m.nv)), rng.normal(size=(n, m.nv)), rng.normal(0.0, 10.0, size=(n, m.nv))


def lean_loop(f, prefix, rows):
    """A Python loop of single calls `f(*prefix, x, …)` over `rows` (lists of 1-D arrays), as lean
    as a user writes one: the bound function and any leading arguments (Pinocchio's model and
    data) in locals, the states by zip, no wrapper; the same for both libraries, so that the
    timing is the call's and not the harness's."""
    if len(rows) == 1:
        (a,) = rows
        if prefix:
            p0, p1 = prefix

            def run():
                for x in a:
                    f(p0, p1, x)

        else:

            def run():
                for x in a:
                    f(x)

    else:
        a, b, c = rows
        if prefix:
            p0, p1 = prefix

            def run():
                for x, y, z in zip(a, b, c):
                    f(p0, p1, x, y, z)

        else:

            def run():
                for x, y, z in zip(a, b, c):
                    f(x, y, z)

    return run


def rows_loop(f, prefix, arrays, kw):
    """`for k in range(n): f(*prefix, A[k], B[k], C[k])` (with `friction="none"` when `kw`): the
    rows indexed in the loop, as lean as `lean_loop`."""
    n = len(arrays[0])
    if len(arrays) == 1:
        (a,) = arrays
        if prefix:
            p0, p1 = prefix

            def run():
                for k in range(n):
                    f(p0, p1, a[k])

        else:

            def run():
                for k in range(n):
                    f(a[k])

    else:
        a, b, c = arrays
        if prefix:
            p0, p1 = prefix

            def run():
                for k in range(n):
                    f(p0, p1, a[k], b[k], c[k])

        elif kw:

            def run():
                for k in range(n):
                    f(a[k], b[k], c[k], friction="none")

        else:

            def run():
                for k in range(n):
                    f(a[k], b[k], c[k])

    return run


def keyword_loop(f, rows):
    """`for x, y, z in zip(...): f(x, y, z, friction="none")`."""
    a, b, c = rows

    def run():
        for x, y, z in zip(a, b, c):
            f(x, y, z, friction="none")

    return run


def bench_robot(name, n_batch, n_single):
    """The cells of one robot: (row, key, work, per) with `work` a function to time and `per`
    the number of states it covers."""
    m = armdyn.load(name)
    q, v, a, tau = states(m, n_batch, 20241215)
    rows = [list(x) for x in (q, v, a, tau)]
    single = [r[:n_single] for r in rows]
    # which state arrays each function takes: q; q, q̇, q̈; q, q̇, τ
    takes = {"mass_matrix": (0,), "inverse_dynamics": (0, 1, 2), "forward_dynamics": (0, 1, 3)}
    ours = {"mass_matrix": m.crba, "inverse_dynamics": m.rnea, "forward_dynamics": m.aba}
    aliases = {"mass_matrix": m.mass_matrix, "inverse_dynamics": m.inverse_dynamics, "forward_dynamics": m.forward_dynamics}
    fortran = [np.asfortranarray(x[:n_single]) for x in (q, v, a, tau)]
    buffers = {"mass_matrix": np.empty((n_batch, m.nv, m.nv)), "inverse_dynamics": np.empty((n_batch, m.nv))}
    buffers["forward_dynamics"] = np.empty((n_batch, m.nv))
    theirs, prefix = {}, ()
    if pin is not None:
        pm = pin.buildModelFromUrdf(str(ROBOTS / URDF[name]))
        pd = pm.createData()
        assert pm.nv == m.nv and [pm.names[i] for i in range(1, pm.njoints)] == m.joint_names
        theirs = {"mass_matrix": pin.crba, "inverse_dynamics": pin.rnea, "forward_dynamics": pin.aba}
        prefix = (pm, pd)

    cells = []
    for fname, f in ours.items():
        row = {"robot": name, "nv": m.nv, "function": fname}
        args = [(q, v, a, tau)[k] for k in takes[fname]]
        cells.append((row, "single", lean_loop(f, (), [single[k] for k in takes[fname]]), n_single))
        alias, one_arg = aliases[fname], len(takes[fname]) == 1
        kw_loop = lean_loop(alias, (), [single[0]]) if one_arg else keyword_loop(alias, [single[k] for k in takes[fname]])
        cells.append((row, "keyword", kw_loop, n_single))
        kw = {} if one_arg else {"friction": "none"}
        cells.append((row, "rows", rows_loop(alias, (), [fortran[k] for k in takes[fname]], kw), n_single))
        cells.append((row, "batch", lambda f=f, args=args: f(*args), n_batch))
        buf = buffers[fname]
        cells.append((row, "batch_out", lambda f=f, args=args, b=buf: f(*args, out=b), n_batch))
        if fname in theirs:
            g = theirs[fname]
            cells.append((row, "pin_single", lean_loop(g, prefix, [single[k] for k in takes[fname]]), n_single))
            cells.append((row, "pin_rows", rows_loop(g, prefix, [fortran[k] for k in takes[fname]], {}), n_single))
            cells.append((row, "pin_loop", lean_loop(g, prefix, [rows[k] for k in takes[fname]]), n_batch))
            # The same numbers from both (Pinocchio's crba fills the upper triangle).
            one = [x[0] for x in args]
            got, exp = f(*one), np.array(g(*prefix, *one))
            if fname == "mass_matrix":
                got, exp = np.triu(got), np.triu(exp)
            assert np.allclose(got, exp, rtol=1e-9, atol=1e-9), fname
    return cells


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--states", type=int, default=20000, help="states per batch")
    p.add_argument("--singles", type=int, default=2000, help="states of the single-call loop")
    p.add_argument("--repeats", type=int, default=15)
    p.add_argument("--robots", nargs="+", default=["ur5", "panda"], choices=sorted(URDF))
    args = p.parse_args()
    print(
        f"armdyn {armdyn.__version__}, Pinocchio {pin.__version__ if pin else '(not installed)'}, "
        f"Python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} CPUs, "
        f"RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS', '(all cores)')}, "
        f"load average {' '.join(f'{x:.1f}' for x in os.getloadavg())}"
    )
    print(f"batch N = {args.states}, single-call loop over {args.singles} states, best of {args.repeats}")
    print()
    cells = []
    for r in args.robots:
        cells += bench_robot(r, args.states, args.singles)
    # Repetitions interleaved over all cells, so that a busy moment of the machine spoils one
    # repetition of many cells rather than every repetition of one; each cell keeps its fastest.
    # The first batch call after the single-call loop wakes the thread pool's workers and costs
    # more (measured: 0.07 against 0.04 µs per state); the two batch cells of a function swap
    # places every other repetition, so that each is timed warm as often as the other.
    swapped = list(cells)
    for i, (_, key, *_rest) in enumerate(cells):
        if key == "batch":
            swapped[i], swapped[i + 1] = cells[i + 1], cells[i]
    for r in range(args.repeats):
        for row, key, work, per in cells if r % 2 == 0 else swapped:
            t0 = time.perf_counter()
            work()
            row[key] = min(row.get(key, np.inf), (time.perf_counter() - t0) / per)
    rows = list({id(row): row for row, *_ in cells}.values())
    us = lambda s: f"{s * 1e6:.3f}"
    names = {"mass_matrix": "crba", "inverse_dynamics": "rnea", "forward_dynamics": "aba"}
    ours = {"mass_matrix": ("crba", "mass_matrix"), "inverse_dynamics": ("rnea", "inverse_dynamics"),
            "forward_dynamics": ("aba", "forward_dynamics")}
    if pin:
        print("Single calls, µs per call (ratio to Pinocchio's call ≤ 0.5):")
        print()
        print("| robot | armdyn (Pinocchio) | plain | Pinocchio | ratio | keyword | ratio | rows `Q[k]` | Pinocchio `Q[k]` | ratio |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        for r in rows:
            plain, alias = ours[r["function"]]
            print(
                f"| {r['robot']} | {plain} / {alias} ({names[r['function']]}) | {us(r['single'])} | {us(r['pin_single'])} "
                f"| **{r['single'] / r['pin_single']:.2f}** | {us(r['keyword'])} | **{r['keyword'] / r['pin_single']:.2f}** "
                f"| {us(r['rows'])} | {us(r['pin_rows'])} | **{r['rows'] / r['pin_rows']:.2f}** |"
            )
        print()
        print("Batches, µs per state (ratio to a loop of Pinocchio calls ≤ 0.1):")
        print()
        print("| robot | nv | armdyn (Pinocchio) | batch | batch `out=` | Pinocchio loop µs/call | batch / loop | `out=` / loop |")
        print("|---|---|---|---|---|---|---|---|")
        for r in rows:
            print(
                f"| {r['robot']} | {r['nv']} | {ours[r['function']][0]} ({names[r['function']]}) | {us(r['batch'])} "
                f"| {us(r['batch_out'])} | {us(r['pin_loop'])} | **{r['batch'] / r['pin_loop']:.3f}** "
                f"| **{r['batch_out'] / r['pin_loop']:.3f}** |"
            )
    else:
        print("| robot | nv | function | plain µs | keyword µs | rows µs | batch µs/state | batch `out=` µs/state |")
        print("|---|---|---|---|---|---|---|---|")
        for r in rows:
            print(
                f"| {r['robot']} | {r['nv']} | {r['function']} | {us(r['single'])} | {us(r['keyword'])} | {us(r['rows'])} "
                f"| {us(r['batch'])} | {us(r['batch_out'])} |"
            )

if __name__ == "__main__":
    main()
