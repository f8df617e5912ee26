#!/usr/bin/env bash
# Runs every fuzz target for SECONDS each (default 60), one after the other on one core, after
# seeding the corpora from the fixtures (seed.sh). Needs the nightly toolchain and cargo-fuzz
# (`cargo install cargo-fuzz`). Crashes land in fuzz/artifacts/TARGET/; the script stops at the
# first target that finds one. libFuzzer runs in this one process (no -jobs, no -fork), so one
# core at a time.
set -euo pipefail
seconds="${1:-60}"
cd "$(dirname "$0")/.."
bash fuzz/seed.sh
for target in $(cargo +nightly fuzz list); do
    echo "== $target: ${seconds} s"
    cargo +nightly fuzz run "$target" -- -max_total_time="$seconds" \
        -print_final_stats=1
done
