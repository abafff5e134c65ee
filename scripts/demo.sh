#!/usr/bin/env bash
# Sets everything up on a fresh Debian 12 machine and runs `ilme demo` on the bundled default
# capture. Results go to ./ilme-demo (or the folder given as the first argument).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$PWD/ilme-demo}"
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
build="${ILME_BUILD_DIR:-$root/build}"
"$build/ilme" demo -o "$out"
