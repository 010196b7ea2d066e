#!/usr/bin/env bash
# Side-by-side timing of armdyn and Pinocchio's C++ (the `native32` build of ../shared/peer:
# header-only, g++ -O3 -march=native) in ONE run on this machine, and the ratio table
# armdyn / Pinocchio per algorithm and model.
#
#   scripts/compare_pinocchio.sh                 # first run: copies the peer, builds it (~10-20 min)
#   PEER_DIR=/tmp/armdyn-peer scripts/compare_pinocchio.sh   # later runs reuse that build (~2 min)
#
# Environment (all optional):
#   PEER_DIR     writable copy of ../shared/peer with .venv/ and build/ (default /tmp/armdyn-peer);
#                created and built when build/bench_pin_native32 is missing, reused otherwise
#   N, REPS      states per repetition and repetitions per round (default 100000, 5), both sides
#   ROUNDS       rounds; each runs, model by model, Pinocchio then armdyn (default 1)
#   MODELS       Pinocchio robots (default "panda ur5 kinova double_pendulum")
#   FLOATING_MODELS   floating-base robots on a free-flyer root (default "solo12 b1-z1", "" for
#                none): the URDFs of crates/armdyn/tests/data/pinocchio-floating/urdf/, Pinocchio's
#                side by buildModelFromUrdf(file, JointModelFreeFlyer()) (scripts/pinocchio_peer/
#                export_floating.py), armdyn's on the same URDF with a `floating` joint
#                `root_joint` from a `world` link written in (into $OUT/urdf/)
#   FLOATING_ALGS   the algorithms timed on them, both sides (default rnea,crba,coriolis,gravity,
#                bias,aba and the derivatives rnea_derivatives,aba_derivatives,gravity_derivatives)
#   PIN_ALGS, ARMDYN_ALGS   the algorithms timed (default: the six of the table, forward_kinematics
#                and the derivatives rnea_derivatives, aba_derivatives, gravity_derivatives; the
#                task-space opt-ins osim_inverse, classical_acceleration, jacobian_time_variation
#                go into the table too when both lists name them)
#   ARMDYN_BIN   an armdyn binary to use instead of building `cargo build --release -p armdyn-cli`
#   ARMDYN_NATIVE=1   build armdyn with RUSTFLAGS="-C target-cpu=native" (into target/native)
#   PIN_BUILD=avx2   time Pinocchio's x86-64-v3 build (AVX2 and FMA, no AVX-512; built on first
#                use) instead of native32: the peer of an armdyn built with
#                RUSTFLAGS="-C target-cpu=x86-64-v3" (pass it as ARMDYN_BIN)
#   CALLGRIND=1  also count instructions per call with valgrind (Pinocchio's AVX2 build, since
#                valgrind cannot run AVX-512; built on first use); CG_MODELS (default panda),
#                CG_ALGS (default "rnea crba aba"), CG_N (default 2000)
#   OUT          output folder (default target/compare_pinocchio): raw outputs and table.md
#
# Pinocchio's side of the floating-base robots needs FreeFlyer joints in the peer's model text
# format, which ../shared/peer/bench_pin.cpp does not read: scripts/pinocchio_peer/bench_pin.cpp
# is the peer's file with them (the peer is rebuilt when its copy differs).
#
# armdyn runs on the same URDFs when its loader can read them. Otherwise (loader not merged yet)
# each robot is replaced by a stand-in of the same size (random:7 for the Panda, random:6 for the
# UR5 and the Kinova, planar2 for the double pendulum), and the table says so: those ratios are
# only a rough indication.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PEER_SRC=${PEER_SRC:-$ROOT/../shared/peer}
PEER_DIR=${PEER_DIR:-${TMPDIR:-/tmp}/armdyn-peer}
N=${N:-100000}
REPS=${REPS:-5}
ROUNDS=${ROUNDS:-1}
MODELS=${MODELS:-"panda ur5 kinova double_pendulum"}
FLOATING_MODELS=${FLOATING_MODELS-"solo12 b1-z1"}
FLOATING_ALGS=${FLOATING_ALGS:-rnea,crba,coriolis,gravity,bias,aba,rnea_derivatives,aba_derivatives,gravity_derivatives}
FLOATING_URDF=$ROOT/crates/armdyn/tests/data/pinocchio-floating/urdf
OVERLAY=$ROOT/scripts/pinocchio_peer
OUT=${OUT:-$ROOT/target/compare_pinocchio}
CALLGRIND=${CALLGRIND:-0}
CG_MODELS=${CG_MODELS:-panda}
CG_ALGS=${CG_ALGS:-"rnea crba aba"}
CG_N=${CG_N:-2000}
PIN_ALGS=${PIN_ALGS:-rnea,crba,coriolis,gravity,nle,aba,rnea_derivatives,aba_derivatives,gravity_derivatives}
ARMDYN_ALGS=${ARMDYN_ALGS:-rnea,crba,coriolis,gravity,bias,aba,forward_kinematics,rnea_derivatives,aba_derivatives,gravity_derivatives}

say() { echo "== $*" >&2; }

# --- Pinocchio ------------------------------------------------------------------------------
PIN="$PEER_DIR/build/bench_pin_native32"
if [ -d "$PEER_DIR" ] && ! cmp -s "$OVERLAY/bench_pin.cpp" "$PEER_DIR/bench_pin.cpp"; then
  say "$PEER_DIR/bench_pin.cpp is not scripts/pinocchio_peer/bench_pin.cpp: rebuilding"
  cp "$OVERLAY/bench_pin.cpp" "$PEER_DIR/bench_pin.cpp"
  rm -f "$PIN"
fi
if [ ! -x "$PIN" ] || [ ! -d "$PEER_DIR/build/models" ]; then
  if [ ! -d "$PEER_DIR" ]; then
    say "copying $PEER_SRC to $PEER_DIR"
    cp -r "$PEER_SRC" "$PEER_DIR"
    chmod -R u+w "$PEER_DIR"
    cp "$OVERLAY/bench_pin.cpp" "$PEER_DIR/bench_pin.cpp"
  fi
  (
    cd "$PEER_DIR"
    if [ ! -x .venv/bin/python ]; then
      say "creating the peer's Python venv (pinned requirements)"
      python3 -m venv .venv
      .venv/bin/pip install -q -r requirements.txt
    fi
    say "building Pinocchio's native32 benchmark (several minutes, up to 4 GB RAM)"
    ./build_bench.sh native32
  )
fi

# Pinocchio's benchmark compiled for AVX2 (valgrind 3.19 cannot decode AVX-512 instructions).
build_pin_avx2() {
  local bin="$PEER_DIR/build/bench_pin_avx2"
  [ -x "$bin" ] && return 0
  say "building Pinocchio's AVX2 benchmark for callgrind (several minutes)"
  (
    cd "$PEER_DIR"
    local prefix defs inc
    prefix=$(.venv/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"] + "/cmeel.prefix")')
    # The definitions of build_bench.sh (exported by Pinocchio's CMake targets).
    defs="-DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS \
      -DBOOST_FUSION_INVOKE_MAX_ARITY=12 -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3 \
      -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0"
    inc="-isystem $prefix/include -isystem $prefix/include/eigen3 -isystem $prefix/include/urdfdom_headers"
    # shellcheck disable=SC2086
    ${CXX:-g++} -std=c++17 -O3 -march=x86-64-v3 -DNDEBUG -DBENCH_NO_URDF -DBENCH_VARIANT='"avx2"' \
      $defs $inc bench_pin.cpp -o build/bench_pin_avx2
  )
}

PIN_BUILD=${PIN_BUILD:-native32}
case "$PIN_BUILD" in
  native32) ;;
  avx2) build_pin_avx2; PIN="$PEER_DIR/build/bench_pin_avx2" ;;
  *) echo "PIN_BUILD must be native32 or avx2, not $PIN_BUILD" >&2; exit 2 ;;
esac

# Pinocchio's floating-base models (build/models/<robot>.txt, FreeFlyer root).
if [ -n "$FLOATING_MODELS" ]; then
  args=()
  for m in $FLOATING_MODELS; do args+=("$m=$FLOATING_URDF/$m.urdf"); done
  "$PEER_DIR/.venv/bin/python" "$OVERLAY/export_floating.py" "$PEER_DIR/build/models" "${args[@]}" >&2
fi

# --- armdyn ---------------------------------------------------------------------------------
if [ -n "${ARMDYN_BIN:-}" ]; then
  ARMDYN=$ARMDYN_BIN
  ARMDYN_BUILD="given binary $ARMDYN_BIN"
elif [ "${ARMDYN_NATIVE:-0}" = 1 ]; then
  say "building armdyn (release, target-cpu=native)"
  (cd "$ROOT" && RUSTFLAGS="-C target-cpu=native" CARGO_TARGET_DIR="$ROOT/target/native" \
    cargo build --release -q -p armdyn-cli)
  ARMDYN="$ROOT/target/native/release/armdyn"
  ARMDYN_BUILD="cargo build --release, RUSTFLAGS=-Ctarget-cpu=native"
else
  say "building armdyn (release)"
  (cd "$ROOT" && cargo build --release -q -p armdyn-cli)
  ARMDYN="${CARGO_TARGET_DIR:-$ROOT/target}/release/armdyn"
  ARMDYN_BUILD="cargo build --release (.cargo/config.toml: -C target-cpu=native on x86_64)"
fi

# armdyn's model for each Pinocchio robot: the same URDF if armdyn can load it, else a stand-in.
urdf_of() {
  python3 -c 'import json,sys; d={r["robot"]: r["urdf_file"] for r in json.load(open(sys.argv[1]))["robots"]}; print(d[sys.argv[2]])' \
    "$PEER_SRC/reference/index.json" "$1"
}
standin_of() {
  case "$1" in
    double_pendulum | double_pendulum_mesh) echo planar2 ;;
    finger_edu) echo random:3 ;;
    ur5 | ur10 | kinova) echo random:6 ;;
    *) echo random:7 ;;
  esac
}
declare -A SPEC
for m in $MODELS; do
  urdf="$PEER_SRC/reference/$(urdf_of "$m")"
  if "$ARMDYN" bench --model "$urdf" --states 1 --reps 1 --json >/dev/null 2>&1; then
    SPEC[$m]=$urdf
  else
    SPEC[$m]=$(standin_of "$m")
    say "armdyn cannot load $urdf yet: using stand-in ${SPEC[$m]} for $m"
  fi
done

# --- the run --------------------------------------------------------------------------------
rm -rf "$OUT"
mkdir -p "$OUT/urdf"
# armdyn's floating-base models: the URDF with a `floating` joint root_joint from a `world` link
# to its root link (what Pinocchio's JointModelFreeFlyer root adds)
for m in $FLOATING_MODELS; do
  python3 - "$FLOATING_URDF/$m.urdf" "$OUT/urdf/$m-floating.urdf" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
links = re.findall(r'<link\s+name="([^"]+)"', text)
children = set(re.findall(r'<child\s+link="([^"]+)"', text))
root = [l for l in links if l not in children]
assert len(root) == 1, root
at = text.index("<link", text.index("<robot"))
joint = (f'<link name="world"/>\n  <joint name="root_joint" type="floating">\n    <parent link="world"/>\n'
         f'    <child link="{root[0]}"/>\n  </joint>\n  ')
open(sys.argv[2], "w").write(text[:at] + joint + text[at:])
PY
  SPEC[$m]=$OUT/urdf/$m-floating.urdf
done
ALL_MODELS="$MODELS $FLOATING_MODELS"
{
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "cpu: $(lscpu | sed -n 's/^Model name: *//p') ($(nproc) cpus)"
  if [ "$PIN_BUILD" = avx2 ]; then pin_flags="-O3 -march=x86-64-v3"; else pin_flags="-O3 -march=native"; fi
  echo "pinocchio: $PIN_BUILD build of $PEER_DIR ($(${CXX:-g++} --version | head -1), $pin_flags)"
  echo "armdyn: $ARMDYN_BUILD, $(rustc --version), commit $(git -C "$ROOT" rev-parse --short HEAD)$(git -C "$ROOT" diff --quiet || echo '+dirty')"
  echo "states: N=$N, reps=$REPS, rounds=$ROUNDS"
  echo "load at start: $(cut -d' ' -f1-3 /proc/loadavg)"
} > "$OUT/meta.txt"
for m in $ALL_MODELS; do echo "model: $m ${SPEC[$m]}" >> "$OUT/meta.txt"; done

for round in $(seq "$ROUNDS"); do
  for m in $ALL_MODELS; do
    pin_algs=$PIN_ALGS armdyn_algs=$ARMDYN_ALGS batch=()
    if [[ " $FLOATING_MODELS " == *" $m "* ]]; then
      pin_algs=${FLOATING_ALGS/bias/nle} armdyn_algs=$FLOATING_ALGS
    fi
    say "round $round/$ROUNDS: $m (Pinocchio, then armdyn on ${SPEC[$m]})"
    "$PIN" "$PEER_DIR/build/models/$m.txt" --label "$m" --n "$N" --reps "$REPS" --algs "$pin_algs" \
      | grep '^RESULT' >> "$OUT/pinocchio.txt"
    "$ARMDYN" bench --model "${SPEC[$m]}" --states "$N" --reps "$REPS" --algs "$armdyn_algs" "${batch[@]}" --json \
      > "$OUT/armdyn-$m-$round.json"
  done
done
echo "load at end: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$OUT/meta.txt"

# --- instruction counts (optional) ----------------------------------------------------------
# Per call = (Ir(reps = 1 + K) − Ir(reps = 1)) / (K · CG_N): the model loading, state
# generation and warm-up cancel out.
if [ "$CALLGRIND" = 1 ]; then
  build_pin_avx2
  ir() { valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>&1 >/dev/null | sed -n 's/.*Collected : *//p'; }
  K=4
  for m in $CG_MODELS; do
    for a in $CG_ALGS; do
      pa=$a; [ "$a" = bias ] && pa=nle
      say "callgrind: $m $a"
      p1=$(ir "$PEER_DIR/build/bench_pin_avx2" "$PEER_DIR/build/models/$m.txt" --n "$CG_N" --reps 1 --algs "$pa")
      p2=$(ir "$PEER_DIR/build/bench_pin_avx2" "$PEER_DIR/build/models/$m.txt" --n "$CG_N" --reps $((1 + K)) --algs "$pa")
      r1=$(ir "$ARMDYN" bench --model "${SPEC[$m]}" --states "$CG_N" --reps 1 --algs "$a")
      r2=$(ir "$ARMDYN" bench --model "${SPEC[$m]}" --states "$CG_N" --reps $((1 + K)) --algs "$a")
      echo "$m $a $(( (p2 - p1) / (K * CG_N) )) $(( (r2 - r1) / (K * CG_N) ))" >> "$OUT/callgrind.txt"
    done
  done
fi

# --- the table ------------------------------------------------------------------------------
PIN_BUILD="$PIN_BUILD" python3 - "$OUT" <<'PY'
import glob, json, os, statistics, sys

out = sys.argv[1]
meta = open(os.path.join(out, "meta.txt")).read().splitlines()
spec = {l.split()[1]: l.split()[2] for l in meta if l.startswith("model: ")}
pin = {}  # (model, alg) -> list of ns per repetition
for line in open(os.path.join(out, "pinocchio.txt")):
    f = line.split()
    alg = "bias" if f[3] == "nle" else f[3]
    pin.setdefault((f[2], alg), []).extend(float(x) for x in f[7:])
arm, nv, lanes = {}, {}, {}
batch = {}  # (model, alg) -> [(f64 ns per state, SIMD ns per state)], one per round
for path in sorted(glob.glob(os.path.join(out, "armdyn-*.json"))):
    j = json.load(open(path))
    m = os.path.basename(path)[len("armdyn-"):].rsplit("-", 1)[0]
    nv[m] = j["nv"]
    for alg, t in j["algorithms"].items():
        arm.setdefault((m, alg), []).extend(t["reps_ns"])
    if j.get("batch"):
        lanes[m] = (j["batch"]["lanes"], j["batch"]["wide_lanes"])
        for alg, t in j["batch"]["algorithms"].items():
            batch.setdefault((m, alg), []).append((t["scalar_ns_per_state"], t["simd_ns_per_state"]))

algs = ["rnea", "crba", "coriolis", "gravity", "bias", "aba", "rnea_derivatives", "aba_derivatives", "gravity_derivatives",
        "osim_inverse", "classical_acceleration", "jacobian_time_variation"]
algs = [a for a in algs if any(k[1] == a for k in pin) or any(k[1] == a for k in arm)]
models = list(spec)
med = lambda x: statistics.median(x)
lines = [l for l in meta if not l.startswith("model: ")]
standins = {m: s for m, s in spec.items() if not s.endswith(".urdf")}
floating = {m for m, s in spec.items() if s.endswith("-floating.urdf")}
def table(stat):
    """The ratio table with one statistic of each side's repetitions."""
    rows = ["| robot (armdyn model) | nv | " + " | ".join(algs) + " |", "|---" * (len(algs) + 2) + "|"]
    for m in models:
        label = f"{m} ({spec[m]} stand-in)" if m in standins else f"{m} (free-flyer)" if m in floating else m
        cells = []
        for a in algs:
            p, r = pin.get((m, a)), arm.get((m, a))
            if not p or not r:
                cells.append("–")
                continue
            ratio = stat(r) / stat(p)
            mark = "" if ratio <= 0.5 else " ✗"
            cells.append(f"**{ratio:.2f}**{mark} ({stat(r):.0f} / {stat(p):.0f})")
        rows.append(f"| {label} | {nv.get(m, '?')} | " + " | ".join(cells) + " |")
    return rows

rows = table(med)

def batch_table():
    """The SIMD lanes against the f64 path of the same batch and against Pinocchio's call."""
    balgs = [a for a in ("rnea", "crba", "aba", "gravity", "bias") if any(k[1] == a for k in batch)]
    rows = ["| robot | lanes | " + " | ".join(balgs) + " |", "|---" * (len(balgs) + 2) + "|"]
    for m in models:
        if m not in lanes:
            continue
        cells = []
        for a in balgs:
            b, p = batch.get((m, a)), pin.get((m, a))
            if not b:
                cells.append("–")
                continue
            f64, simd = med([x[0] for x in b]), med([x[1] for x in b])
            cell = f"**{simd / f64:.2f}**{'' if simd / f64 <= 0.5 else ' ✗'}"
            if p:
                cell += f" · **{simd / med(p):.3f}**{'' if simd / med(p) <= 0.2 else ' ✗'}"
            cells.append(cell + f" ({simd:.0f} / {f64:.0f})")
        rows.append(f"| {m} | {lanes[m][0]} ({lanes[m][1]} wide) | " + " | ".join(cells) + " |")
    return rows if len(rows) > 2 else []
# The same with the fastest repetition of each side: on a shared machine a slow phase can hit
# most repetitions of one side's block; the minima are what each side does undisturbed.
rows_min = table(min)

text = ["# armdyn / Pinocchio (" + os.environ.get("PIN_BUILD", "native32") + "), median ns per call: ratio (armdyn / Pinocchio)", ""]
text += ["    " + l for l in lines] + [""]
text += rows + [""]
text += ["Fastest repetition of each side (min ns per call): ratio (armdyn / Pinocchio)", ""]
text += rows_min + [""]
brows = batch_table()
if brows:
    text += ["Batches (armdyn bench's batch section, ns per state, median over rounds): SIMD / f64 path · SIMD / Pinocchio's",
             "median call (SIMD ns / f64 ns); targets ≤ 0.5 and ≤ 0.2", ""]
    text += brows + [""]
text.append("Target: ratio ≤ 0.5 (✗ = missed, judged on the unrounded ratio). Pinocchio crba fills the upper triangle, armdyn the full M;")
text.append("bias = Pinocchio nonLinearEffects; coriolis = computeCoriolisMatrix; gravity = computeGeneralizedGravity;")
text.append("*_derivatives = computeRNEADerivatives, computeABADerivatives, computeGeneralizedGravityDerivatives.")
if any(a in algs for a in ("osim_inverse", "classical_acceleration", "jacobian_time_variation")):
    text.append("Task space, on the last joint's frame (LOCAL_WORLD_ALIGNED): osim_inverse = Λ⁻¹ (6 × 6) by computeMinverse,")
    text.append("computeJointJacobian and J M⁻¹ Jᵀ against armdyn's osim_inertia_inverse (M's sparse factor); classical_acceleration =")
    text.append("forwardKinematics(q, v, a) + getClassicalAcceleration; jacobian_time_variation = computeJointJacobiansTimeVariation +")
    text.append("getJointJacobianTimeVariation against armdyn's frame_jacobian_time_variation (J̇ and J).")
fk = [(m, med(arm[(m, "forward_kinematics")])) for m in models if (m, "forward_kinematics") in arm]
if fk:
    text.append("armdyn forward_kinematics (no Pinocchio counterpart in bench_pin): "
                + ", ".join(f"{m} {v:.0f} ns" for m, v in fk) + ".")
if standins:
    text.append("")
    text.append("**Rough indication only:** armdyn could not load the URDFs, so it ran on stand-ins of the same")
    text.append("size (random chains with random axes and full inertias, planar2 for the double pendulum),")
    text.append("while Pinocchio ran on the real robots. The costs depend mostly on nv, not on the numbers.")
cg = os.path.join(out, "callgrind.txt")
if os.path.exists(cg):
    text += ["", "Instructions per call (valgrind --tool=callgrind; Pinocchio built -O3 -march=x86-64-v3):", "",
             "| robot | algorithm | Pinocchio | armdyn | ratio |", "|---|---|---|---|---|"]
    for line in open(cg):
        m, a, p, r = line.split()
        text.append(f"| {m} | {a} | {int(p)} | {int(r)} | {int(r) / int(p):.2f} |")
open(os.path.join(out, "table.md"), "w").write("\n".join(text) + "\n")
print("\n".join(text))
PY
say "raw results and table.md in $OUT"
