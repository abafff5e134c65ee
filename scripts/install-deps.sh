#!/usr/bin/env bash
# Installs every Debian 12 package Ilme needs to build, test and run. Idempotent and
# non-interactive: packages already present are skipped, so running it twice is cheap.
set -euo pipefail

packages=(
  # toolchain (dpkg-dev and file: CPack's .deb, scripts/package.sh)
  build-essential cmake ninja-build pkg-config git dpkg-dev file
  # fuzzing (scripts/fuzz.sh): Debian's clang 14 and libFuzzer
  clang-14 libfuzzer-14-dev
  # libraries of the design card
  qt6-base-dev qt6-multimedia-dev libqt6opengl6-dev
  libopencv-dev
  libavcodec-dev libavformat-dev libavutil-dev libswscale-dev libswresample-dev
  libirrlicht-dev libglm-dev catch2 libgl-dev
  # the animator's own character (src/character/import*.cpp): glTF / VRM and FBX / Collada
  libtinygltf-dev libassimp-dev
  # zip exports of phone sensor apps (src/sensors/zip_archive.cpp)
  libzip-dev
  # headless running and testing: X server, media tools, Qt Multimedia's GStreamer backend
  xvfb xauth ffmpeg gstreamer1.0-plugins-base gstreamer1.0-plugins-good
  # export tests: Blender imports the .glb and .bvh files (its glTF importer needs numpy)
  blender python3-numpy
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# npm for the project-local test tools (Debian's, unless a Node.js with npm is already installed).
if ! command -v npm >/dev/null 2>&1; then
  missing+=(npm)
fi
# The Khronos glTF-Validator for the export tests, pinned in tools/package.json, installed into
# tools/node_modules (git-ignored); skipped when already there.
node_tools() {
  local tools
  tools="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/tools"
  if [ ! -f "$tools/node_modules/gltf-validator/package.json" ]; then
    echo "install-deps: installing the glTF validator into tools/node_modules"
    npm install --prefix "$tools" --no-audit --no-fund --loglevel=error
  fi
}

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages are present"
  node_tools
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  sudo="sudo"
fi
echo "install-deps: installing ${#missing[@]} package(s): ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
node_tools
