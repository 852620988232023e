#!/usr/bin/env bash
# Fails if the headless core crate depends (directly or transitively) on a GUI
# or windowing crate. The core must run in scripts, test suites and clusters.
set -euo pipefail
cd "$(dirname "$0")/.."
forbidden='^(eframe|egui|egui-wgpu|egui_plot|egui-winit|epaint|wgpu|wgpu-core|wgpu-hal|winit|glow|rfd) '
tree=$(cargo tree -p overshoot-core -e normal,build --prefix none --no-dedupe --locked 2>/dev/null || cargo tree -p overshoot-core -e normal,build --prefix none --no-dedupe)
if offenders=$(printf '%s\n' "$tree" | grep -E "$forbidden" | sort -u) && [ -n "$offenders" ]; then
  echo "overshoot-core must stay headless, but it depends on:" >&2
  printf '%s\n' "$offenders" >&2
  exit 1
fi
echo "headless core check: overshoot-core has no GUI/windowing dependency"
