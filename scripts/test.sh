#!/usr/bin/env bash
# The README's test command: installs what the tests need on a fresh Debian
# machine (system packages via apt), then runs every check CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-system-deps.sh
scripts/check.sh
