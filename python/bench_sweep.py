"""Benchmark of armdyn.sweep: simulated steps per second (simulate_many) and samples per second
(sample_dynamics) with the serial backend and with Ray on 1 and 2 workers, Ray's cost per task,
and what that cost does to sweeps of small cases with one case per task against the default
task size.

    pip install "./python[ray]"
    python python/bench_sweep.py            # ~2 min on 2 cores; prints Markdown tables

Every timing is the fastest of --repeats runs, after a warm-up run that starts the workers.
"""

import argparse
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

# `python python/bench.py` puts python/ first on sys.path, where the source folder armdyn/ (no
# compiled extension in it) would shadow the installed package: take that entry out.
sys.path = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]

import armdyn  # noqa: E402
from armdyn import sweep


def payload_cases(n, seed=0):
    """The README's study: computed torque on the UR5 with a controller that does not know
    the payload (0–5 kg at 5 cm from the flange)."""
    rng = np.random.default_rng(seed)
    a, f = 0.4, 0.5
    return [
        dict(controller="computed-torque", q0=np.zeros(6), qd0=np.full(6, a * 2 * np.pi * f), setpoint=np.zeros(6),
             amplitude=a, frequency=f, kp=100.0, kd=20.0, controller_model="nominal",
             payload={"mass": float(rng.uniform(0, 5)), "com": [0.0, 0.0, 0.05], "frame": "tool0"})
        for _ in range(n)
    ]


def spin(n):
    """Plain CPU work (no armdyn, no Ray)."""
    x = 0
    for k in range(n):
        x += k * k % 7
    return x


def machine_parallelism(repeats):
    """What two processes get from this machine now: the speed-up of 2 processes over 1 on
    the same fixed work (2.0 on two idle cores; less when other jobs hold the cores)."""
    from concurrent.futures import ProcessPoolExecutor

    work = [3_000_000] * 4
    with ProcessPoolExecutor(1) as one, ProcessPoolExecutor(2) as two:
        list(one.map(spin, work[:1]))
        list(two.map(spin, work[:2]))
        t1, _ = best(lambda: list(one.map(spin, work)), repeats)
        t2, _ = best(lambda: list(two.map(spin, work)), repeats)
    return t1 / t2


def best(fn, repeats):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def task_overhead(ray, repeats):
    """Ray's cost per task: a no-op task, one at a time (the round trip), and 2000 at once
    on 2 CPUs (the cost each task adds to a full pipeline)."""

    @ray.remote(num_cpus=1)
    def noop(x):
        return x

    ray.get([noop.remote(k) for k in range(50)])  # warm: workers up
    one, _ = best(lambda: [ray.get(noop.remote(k)) for k in range(200)], repeats)
    many, _ = best(lambda: ray.get([noop.remote(k) for k in range(2000)]), repeats)
    return one / 200, many / 2000


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=128, help="payload cases of simulate_many")
    ap.add_argument("--duration", type=float, default=2.0, help="simulated seconds per case (dt = 1 ms)")
    ap.add_argument("--samples", type=int, default=400_000, help="samples of sample_dynamics (panda)")
    ap.add_argument("--shard-size", type=int, default=50_000)
    ap.add_argument("--small-cases", type=int, default=2000, help="cases of 10 steps, for the task-size table")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()

    import ray
    import pyarrow

    # Ray starts its workers 15 steps nicer than itself; on a shared machine that alone makes
    # them lose to the serial run in this process. Same niceness for both here.
    os.environ.setdefault("RAY_worker_niceness", "0")
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False)
    print(
        f"armdyn {armdyn.__version__}, Ray {ray.__version__}, pyarrow {pyarrow.__version__}, "
        f"Python {platform.python_version()}, {os.cpu_count()} CPUs, niceness {os.nice(0)} "
        f"(Ray workers too), load average "
        + " ".join(f"{x:.1f}" for x in os.getloadavg())
    )

    # Start the workers of the sweep's tasks (their own pool: they run with RAYON_NUM_THREADS=1)
    # on both CPUs, so that no timing below includes a worker's start.
    warm = ray.remote(lambda s: time.sleep(s)).options(num_cpus=1, runtime_env={"env_vars": {"RAYON_NUM_THREADS": "1"}})
    ray.get([warm.remote(1.0) for _ in range(4)])
    print(f"two processes of plain Python work run {machine_parallelism(args.repeats):.2f}× as fast as one, on this machine now")
    one, many = task_overhead(ray, args.repeats)
    print("\n| Ray cost per task | µs |\n|---|---|")
    print(f"| round trip, one task at a time (submit, run a no-op, get) | {one * 1e6:.0f} |")
    print(f"| 2000 no-op tasks at once on 2 CPUs, per task | {many * 1e6:.0f} |")

    cases = payload_cases(args.cases)
    steps_per_case = round(args.duration / 1e-3)
    runs = [("serial", {}), ("ray, 1 worker", dict(backend="ray", num_cpus=1)), ("ray, 2 workers", dict(backend="ray", num_cpus=2))]
    print(f"\n| simulate_many: {args.cases} UR5 cases × {steps_per_case} rk4 steps | s | steps/s | speed-up |\n|---|---|---|---|")
    reference = None
    for name, kw in runs:
        sweep.simulate_many("ur5", cases[:4], duration=0.05, **kw)  # warm-up
        seconds, out = best(lambda: sweep.simulate_many("ur5", cases, duration=args.duration, **kw), args.repeats)
        assert all(r["error"] is None for r in out)
        reference = reference or seconds
        print(f"| {name} | {seconds:.2f} | {args.cases * steps_per_case / seconds:,.0f} | {reference / seconds:.2f} |")

    print(f"\n| sample_dynamics: {args.samples:,} Panda samples (q̈, M, g) in shards of {args.shard_size:,} to Parquet | s | samples/s | speed-up |\n|---|---|---|---|")
    reference = None
    with tempfile.TemporaryDirectory() as tmp:
        serial_threads = os.environ.get("RAYON_NUM_THREADS", "all cores")
        for name, kw in [(f"serial (batch functions on {serial_threads})", {})] + runs[1:]:
            out_dir = os.path.join(tmp, name.split()[0] + str(kw.get("num_cpus", 0)))
            sweep.sample_dynamics("panda", n=2 * args.shard_size, shard_size=args.shard_size, out_dir=out_dir, **kw)
            seconds, _ = best(
                lambda: sweep.sample_dynamics("panda", n=args.samples, seed=1, shard_size=args.shard_size, out_dir=out_dir, **kw),
                args.repeats,
            )
            reference = reference or seconds
            print(f"| {name} | {seconds:.2f} | {args.samples / seconds:,.0f} | {reference / seconds:.2f} |")

    small = [dict(q0=np.full(6, 0.1 * (k % 10))) for k in range(args.small_cases)]
    print(f"\n| simulate_many: {args.small_cases} cases of 10 steps, Ray on 2 workers | cases per task | tasks | s | cases/s |\n|---|---|---|---|---|")
    for label, per_task in [("one case per task", 1), ("the default (TASK_SECONDS, TASKS_PER_CPU)", None)]:
        seconds, _ = best(lambda: sweep.simulate_many("ur5", small, duration=0.01, backend="ray", num_cpus=2, cases_per_task=per_task), args.repeats)
        chosen = per_task or sweep._cases_per_task(sweep._model("ur5"), small, dict(duration=0.01, dt=1e-3, integrator="rk4"), 2)
        print(f"| {label} | {chosen} | {-(-args.small_cases // chosen)} | {seconds:.2f} | {args.small_cases / seconds:,.0f} |")
    serial_small, _ = best(lambda: sweep.simulate_many("ur5", small, duration=0.01), args.repeats)
    print(f"| serial backend (reference) | – | – | {serial_small:.2f} | {args.small_cases / serial_small:,.0f} |")
    ray.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
