#!/usr/bin/env bash
# The README's run command: installs the runtime packages (Mesa software
# rendering, X11 client libraries) if missing, then opens the app on its
# built-in default scene. Extra arguments go to the app.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-system-deps.sh
if [ -z "${DISPLAY:-}" ] && [ -z "${WAYLAND_DISPLAY:-}" ]; then
  echo "no display found: starting the app under Xvfb (virtual display)" >&2
  exec xvfb-run -a -s "-screen 0 1600x1000x24" cargo run --release --locked -- "$@"
fi
exec cargo run --release --locked -- "$@"
