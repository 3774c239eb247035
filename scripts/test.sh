#!/usr/bin/env bash
# The project's one test command: Rust core tests, then the Python tests against the installed package.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test -p deorbit-core --quiet
python -m pytest -q "$@"
