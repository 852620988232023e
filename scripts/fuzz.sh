#!/usr/bin/env bash
# Fuzz one reader of outside input with libFuzzer (cargo fuzz, nightly):
#
#   scripts/fuzz.sh TARGET [SECONDS]     run TARGET for SECONDS (default 300)
#   scripts/fuzz.sh --list               list the targets
#
# Installs cargo-fuzz if it is missing. Seeds come from fuzz/seeds/TARGET
# (written by the ignored test `fuzz_seeds` from the project's fixtures and
# writers when missing); new inputs go to $FUZZ_CORPUS_DIR/TARGET
# (default /var/tmp/overshoot-fuzz-corpus), crashes to fuzz/artifacts/TARGET.
# Limits of docs/reliability.md: 1 s per input, 2 GiB RSS, 1 GiB per malloc.
# The last lines printed are the run's executions and seconds.
# Builds go to $FUZZ_TARGET_DIR (default /var/tmp/overshoot-fuzz-target).
set -euo pipefail
cd "$(dirname "$0")/.."

targets=$(sed -n 's/^name = "\([a-z_0-9]*\)"$/\1/p' fuzz/Cargo.toml | grep -v '^overshoot-fuzz$')
if [ "${1:-}" = "--list" ]; then
  echo "$targets"
  exit 0
fi
target=${1:?usage: scripts/fuzz.sh TARGET [SECONDS]  (scripts/fuzz.sh --list)}
seconds=${2:-300}
if ! grep -qx "$target" <<<"$targets"; then
  echo "unknown target '$target'; targets:" >&2
  echo "$targets" >&2
  exit 2
fi

if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
  echo "installing cargo-fuzz (cargo install cargo-fuzz --locked)" >&2
  cargo install cargo-fuzz --locked
fi

if [ ! -d "fuzz/seeds/$target" ]; then
  echo "writing the seed corpora (fuzz_seeds test)" >&2
  cargo test -p overshoot-core --locked --test fuzz_seeds -- --ignored
fi

corpus="${FUZZ_CORPUS_DIR:-/var/tmp/overshoot-fuzz-corpus}/$target"
log_dir="${FUZZ_LOG_DIR:-/var/tmp/overshoot-fuzz-logs}"
mkdir -p "$corpus" "$log_dir" "fuzz/artifacts/$target"
log="$log_dir/$target.log"
start=$(date +%s)
status=0
CARGO_TARGET_DIR="${FUZZ_TARGET_DIR:-/var/tmp/overshoot-fuzz-target}" \
  cargo +nightly fuzz run --fuzz-dir fuzz "$target" "$corpus" "fuzz/seeds/$target" -- \
  -max_total_time="$seconds" -timeout=1 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
  -print_final_stats=1 2>&1 | tee "$log" || status=$?
end=$(date +%s)
execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
echo "== $target: ${execs:-?} executions in $((end - start)) s (exit $status); log $log"
exit "$status"
