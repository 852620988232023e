#!/usr/bin/env bash
# Installs the Debian packages that building, running and testing Overshoot need
# on a fresh machine: Xvfb (a virtual X display for the app under CI), Mesa's
# software Vulkan (lavapipe) and GL (llvmpipe) so wgpu renders without a GPU,
# and the X11/xkb client libraries winit loads at run time.
# Idempotent: does nothing when everything is already installed.
set -euo pipefail
packages=(
  xvfb xauth
  mesa-vulkan-drivers libvulkan1 vulkan-tools
  libgl1-mesa-dri libegl1 libegl-mesa0
  libx11-6 libxcursor1 libxrandr2 libxi6 libx11-xcb1
  libxkbcommon0 libxkbcommon-x11-0 libwayland-client0
  fonts-dejavu-core
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "installing: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
