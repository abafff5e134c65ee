#!/usr/bin/env bash
# Configures and builds Ilme into build/ (Release with debug info). Used by demo.sh and test.sh.
# ILME_BUILD_DIR picks another folder; ILME_WERROR=ON turns warnings into errors (CI);
# ILME_SANITIZE=address,undefined builds everything with those sanitizers (test.sh --sanitize).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${ILME_BUILD_DIR:-$root/build}"
args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DILME_WERROR="${ILME_WERROR:-OFF}"
      -DILME_SANITIZE="${ILME_SANITIZE:-}")
# ccache, where installed, makes rebuilds in a second checkout or build folder cheap.
if command -v ccache >/dev/null 2>&1; then
  args+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S "$root" -B "$build" -G Ninja "${args[@]}" >/dev/null
cmake --build "$build" --parallel "$(nproc)"
