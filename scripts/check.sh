#!/usr/bin/env bash
# Everything CI checks, in the order that fails fastest: formatting, the
# headless-core rule, clippy with warnings as errors, the test suite (unit,
# analytic and GUI tests in the test profile, which optimises the core), then
# the slow verification tests in release mode.
# Assumes the system packages are installed (scripts/test.sh does that first).
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=${CARGO_TERM_COLOR:-never}

step() { printf '\n=== %s ===\n' "$*"; }

step "format"
cargo fmt --all --check

step "headless core"
scripts/check-headless-core.sh

step "clippy"
cargo clippy --workspace --all-targets --locked -- -D warnings

# winit/wgpu want a private runtime directory; CI shells often have none.
if [ -z "${XDG_RUNTIME_DIR:-}" ] || [ ! -d "${XDG_RUNTIME_DIR}" ]; then
  XDG_RUNTIME_DIR=$(mktemp -d -t overshoot-xdg.XXXXXX)
  chmod 700 "$XDG_RUNTIME_DIR"
  export XDG_RUNTIME_DIR
fi

step "tests"
# GUI tests render through wgpu on Mesa's software Vulkan (lavapipe); no display needed,
# except the autosave kill test (tests/recovery_kill.rs), which starts its own Xvfb.
cargo test --workspace --locked

step "slow verification tests (release)"
# tests/fit_full_chain.rs runs outside CI, by hand: the full-chain
# calibration of the fit intervals (5 full FE truths, 20 rendered
# recordings, 20 fits; ≈ 30 min) and the fits of one recording's frames
# three ways (≈ 6 min) are measurements too long for CI (issue 14).
cargo test --release --locked -p overshoot-core -- --ignored \
  --skip full_chain_fits_recover --skip the_fit_of_the_ideal

step "optics against independent software (ray-optics from PyPI)"
# Builds the same eye in ray-optics from `overshoot-cli optics --json` and
# compares real-ray Purkinje spots and dx_P4-P1 for several poses; fails on a
# spot difference above 0.01 um. Creates its own venv under /var/tmp.
cargo build --workspace --locked   # already built by the tests: same features, no rebuild
python3 scripts/check_optics_external.py --cli "${CARGO_TARGET_DIR:-target}/debug/overshoot-cli"
