#!/usr/bin/env bash
# Benchmark of `armdyn symbolic` (a benchmark, not a test): generated C and Rust inverse
# dynamics against armdyn's own rnea, per call; the operation counts of the generated code
# beside the textbook counts of the recursive Newton–Euler algorithm; generation times.
#
#   scripts/bench_symbolic.sh [MODEL...]        (default: ur5 puma560)
#
# Builds the release binary, writes the generated code and drivers into a temporary folder,
# compiles C with `cc -O2 -march=native` and Rust with `rustc -C opt-level=3 -C
# target-cpu=native` (as the workspace builds armdyn), and times 1000 random states × 1000
# repetitions. Textbook counts: Luh, Walker & Paul (1980) as tabulated by Hollerbach (1980),
# 150n − 48 multiplications and 131n − 48 additions for n revolute joints.
set -euo pipefail
cd "$(dirname "$0")/.."
models=("$@")
[ ${#models[@]} -eq 0 ] && models=(ur5 puma560)
cargo build --release -q -p armdyn-cli
bin=target/release/armdyn
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "generation time (M, C, g, tau, C code), best of 3:"
for m in puma560 panda "${models[@]}"; do
    best=1e9
    for _ in 1 2 3; do
        t0=$(date +%s.%N); "$bin" symbolic --model "$m" --format c --output "$tmp/gen_time.c"; t1=$(date +%s.%N)
        best=$(echo "$t0 $t1 $best" | awk '{d = $2 - $1; print (d < $3 ? d : $3)}')
    done
    printf "  %-10s %.3f s\n" "$m" "$best"
done
echo

printf "%-10s %4s %12s %12s %12s %8s %8s   %s\n" model nv "rnea ns" "C ns" "Rust ns" "C/rnea" "Rust/rnea" "ops of generated inverse_dynamics | textbook RNEA"
for m in "${models[@]}"; do
    "$bin" symbolic --model "$m" --format c --name arm --output "$tmp/gen.c"
    "$bin" symbolic --model "$m" --format rust --name arm --output "$tmp/gen.rs"
    n=$(grep -o "([0-9]* joints)" "$tmp/gen.c" | grep -o "[0-9]*")
    ops=$(grep "^ \* mass_matrix" "$tmp/gen.c" | sed 's/.*inverse_dynamics: //; s/\.$//')
    cat > "$tmp/main.c" <<C
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "gen.c"
#define N $n
#define S 1000
int main(void) {
    static double q[S][N], qd[S][N], qdd[S][N];
    srand(1);
    for (int s = 0; s < S; s++) for (int i = 0; i < N; i++) {
        q[s][i] = 6.0 * rand() / RAND_MAX - 3.0; qd[s][i] = 4.0 * rand() / RAND_MAX - 2.0; qdd[s][i] = 2.0 * rand() / RAND_MAX - 1.0;
    }
    double tau[N], sink = 0.0, best = 1e30;
    for (int rep = 0; rep < 7; rep++) {
        struct timespec a, b;
        clock_gettime(CLOCK_MONOTONIC, &a);
        for (int r = 0; r < 1000; r++) for (int s = 0; s < S; s++) { arm_inverse_dynamics(q[s], qd[s], qdd[s], tau); sink += tau[0]; }
        clock_gettime(CLOCK_MONOTONIC, &b);
        double ns = ((b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec)) / (1000.0 * S);
        if (ns < best) best = ns;
    }
    printf("%.1f\n", best);
    return sink == 12345.678;
}
C
    cc -std=gnu99 -O2 -march=native -o "$tmp/main_c" "$tmp/main.c" -lm
    cat > "$tmp/main.rs" <<R
include!("gen.rs");
fn main() {
    const N: usize = $n;
    const S: usize = 1000;
    let mut seed = 1u64;
    let mut rnd = |k: f64| { seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407); k * (((seed >> 11) as f64) / ((1u64 << 53) as f64) - 0.5) };
    let states: Vec<[[f64; N]; 3]> = (0..S).map(|_| [[0; N].map(|_| rnd(6.0)), [0; N].map(|_| rnd(4.0)), [0; N].map(|_| rnd(2.0))]).collect();
    let (mut sink, mut best) = (0.0, f64::INFINITY);
    for _ in 0..7 {
        let t = std::time::Instant::now();
        for _ in 0..1000 { for s in &states { sink += std::hint::black_box(arm::inverse_dynamics(&s[0], &s[1], &s[2]))[0]; } }
        best = best.min(t.elapsed().as_nanos() as f64 / (1000 * S) as f64);
    }
    println!("{best:.1}");
    std::process::exit((sink == 12345.678) as i32);
}
R
    rustc --edition 2021 -C opt-level=3 -C target-cpu=native -o "$tmp/main_rs" "$tmp/main.rs"
    c_ns=$("$tmp/main_c")
    rs_ns=$("$tmp/main_rs")
    rnea_ns=$("$bin" bench --model "$m" --algs rnea --states 1000 --reps 7 | awk '$1 == "rnea" {print $3}')
    text=$(awk -v n="$n" 'BEGIN {printf "%d mul, %d add", 150 * n - 48, 131 * n - 48}')
    printf "%-10s %4s %12s %12s %12s %8.2f %8.2f   %s | %s\n" "$m" "$n" "$rnea_ns" "$c_ns" "$rs_ns" \
        "$(echo "$c_ns $rnea_ns" | awk '{print $1 / $2}')" "$(echo "$rs_ns $rnea_ns" | awk '{print $1 / $2}')" "$ops" "$text"
done
