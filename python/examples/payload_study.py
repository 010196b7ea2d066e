"""A payload-uncertainty study of a computed-torque controller on the UR5, with armdyn.sweep.

The controller computes τ = M̂ (q̈_ref + Kd ė + Kp e) + Ĉ q̇ + ĝ with the arm's catalogue model
(no payload), at 1 kHz with the torque held between samples; the simulated arm carries an
unknown payload: 0–5 kg (the UR5's rating), its centre of mass up to 10 cm beyond the flange
and a few cm off axis. Every joint tracks 0.4 sin(π t) rad for 2 s. The study reports the
distribution of the largest tracking error of each run and plots it against the payload.

    python python/examples/payload_study.py                        # serial, 200 cases, ~10 s
    python python/examples/payload_study.py --backend ray          # a local Ray runtime
    python python/examples/payload_study.py --backend ray --address auto --cases 20000   # a cluster
    python python/examples/payload_study.py --plot docs/images/payload_study.png          # needs matplotlib
"""

import argparse
import sys
import time

import numpy as np

from armdyn import sweep


def cases(n, seed):
    rng = np.random.default_rng(seed)
    a, f = 0.4, 0.5
    out = []
    for _ in range(n):
        payload = {
            "mass": float(rng.uniform(0.0, 5.0)),
            "com": [float(rng.normal(0, 0.02)), float(rng.normal(0, 0.02)), float(rng.uniform(0.0, 0.1))],
            "frame": "tool0",
        }
        out.append(dict(
            controller="computed-torque", controller_model="nominal", payload=payload,
            q0=np.zeros(6), qd0=np.full(6, a * 2 * np.pi * f),  # on the reference at t = 0
            setpoint=np.zeros(6), amplitude=a, frequency=f, kp=400.0, kd=40.0,  # ω = 20 rad/s, ζ = 1
        ))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--backend", default="serial", choices=sweep.BACKENDS)
    ap.add_argument("--address", default=None, help="Ray: None (local), auto, ray://head:10001, host:port")
    ap.add_argument("--out-dir", default=None, help="each run's trajectory as Parquet here")
    ap.add_argument("--plot", default=None, help="save the figure here (PNG, needs matplotlib)")
    args = ap.parse_args()

    study = cases(args.cases, args.seed)
    started = time.perf_counter()
    results = sweep.simulate_many("ur5", study, duration=2.0, dt=1e-3, integrator="rk4", backend=args.backend,
                                  address=args.address, out_dir=args.out_dir, progress=True)
    seconds = time.perf_counter() - started
    failed = [r for r in results if r["error"]]
    for r in failed:
        print(f"case {r['case']}: {r['error']}", file=sys.stderr)
    mass = np.array([c["payload"]["mass"] for c in study])
    err = np.array([np.nan if r["error"] else r["max_tracking_error"] for r in results]) * 1e3  # mrad
    steps = sum(r["steps"] for r in results)
    p50, p95, worst = np.nanpercentile(err, [50, 95, 100])
    print(f"{len(results)} cases, {len(failed)} failed, {steps} steps in {seconds:.1f} s ({args.backend})")
    print(f"max tracking error: median {p50:.1f} mrad, 95th percentile {p95:.1f} mrad, worst {worst:.1f} mrad")
    slope = np.polyfit(mass, err, 1)[0]
    print(f"about {slope:.1f} mrad more per kg of payload")

    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
        ax1.hist(err, bins=30, color="#3465a4")
        ax1.axvline(p95, color="#cc0000", ls="--", label=f"95th percentile {p95:.0f} mrad")
        ax1.set(xlabel="max tracking error over the run (mrad)", ylabel="runs",
                title=f"UR5, computed torque, unknown payload ({len(results)} runs)")
        ax1.legend()
        off_axis = [np.hypot(*c["payload"]["com"][:2]) * 100 for c in study]
        ax2.scatter(mass, err, s=8, c=off_axis, cmap="viridis")
        ax2.set(xlabel="payload mass (kg)", ylabel="max tracking error (mrad)", title="error against the payload")
        fig.colorbar(ax2.collections[0], ax=ax2, label="centre of mass off the flange's axis (cm)")
        fig.savefig(args.plot, dpi=110)
        print(f"plot: {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
