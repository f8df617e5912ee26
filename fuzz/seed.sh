#!/usr/bin/env bash
# Copies the repository's fixtures into the fuzz targets' seed corpora (fuzz/corpus/TARGET/),
# each file under its path with `/` turned into `__`, so a seed names the fixture it came from.
# The corpora are not committed: this script makes them again from the fixtures.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"

seed() {
    local target="$1"
    shift
    mkdir -p "fuzz/corpus/$target"
    local n=0
    for file in "$@"; do
        [ -f "$file" ] || continue
        cp "$file" "fuzz/corpus/$target/${file//\//__}"
        n=$((n + 1))
    done
    echo "$target: $n seed files"
}

shopt -s nullglob globstar
seed model_loader models/*.ron crates/qcm-model/tests/fixtures/*.ron \
    crates/qcm-scenario/tests/bad/models/*.ron
seed scenario_loader scenarios/**/*.ron crates/qcm-scenario/tests/bad/*.ron
seed trace_reader crates/qcm-learn/tests/traces/*.csv
# random_plan reads its bytes as choices, not text: it starts from nothing.
mkdir -p fuzz/corpus/random_plan
