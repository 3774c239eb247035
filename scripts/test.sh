#!/usr/bin/env bash
# The project's one test command: formatting and lint checks, the Rust core tests, then the Python
# tests against the installed package.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all --check
ruff check python tests benchmarks scripts
cargo clippy --workspace --all-targets --quiet -- -D warnings
cargo test -p deorbit-core --quiet
python -m pytest -q "$@"
