#!/usr/bin/env bash
# Regenerates the reference recordings listed in recordings/references.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
grep -v '^#' recordings/references.txt | while read -r name args; do
    [ -n "$name" ] || continue
    # shellcheck disable=SC2086
    ./target/release/rwsim $args --out "recordings/$name" > /dev/null
    echo "recordings/$name: $(stat -c %s "recordings/$name") bytes"
done
