#!/usr/bin/env bash
# Runs one cargo-fuzz (libFuzzer) target for a number of seconds, on one core:
#
#   scripts/fuzz.sh TARGET [SECONDS] [LIBFUZZER-FLAGS...]   e.g. scripts/fuzz.sh urdf 600 -runs=1000000
#
# Targets (fuzz/fuzz_targets/): urdf, toml_native, toml_dh, eval_line, torque_csv,
# reference_csv, builder, mjcf; their checks are in crates/armdyn/tests/fuzz_check/mod.rs.
# FUZZ_SANITIZER=none skips AddressSanitizer (the code is safe Rust; about twice the executions).
# Needs a nightly toolchain and cargo-fuzz (`cargo install cargo-fuzz`). The working corpus
# grows in fuzz/corpus/TARGET (not committed), starting from the committed seeds in
# fuzz/seeds/TARGET. A crash is written to fuzz/artifacts/TARGET/: copy it to
# crates/armdyn/tests/data/fuzz-regressions/TARGET/ (a short name saying what failed), fix the
# bug, and the ordinary `cargo test` replays it from then on.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../fuzz"
target=${1:?usage: scripts/fuzz.sh TARGET [SECONDS]}
seconds=${2:-60}
shift $(( $# < 2 ? $# : 2 ))
mkdir -p "corpus/$target" "artifacts/$target"
exec cargo +nightly fuzz run ${FUZZ_SANITIZER:+-s $FUZZ_SANITIZER} "$target" "corpus/$target" "seeds/$target" -- \
    -max_total_time="$seconds" -rss_limit_mb=4096 -max_len=65536 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="artifacts/$target/" "$@"
