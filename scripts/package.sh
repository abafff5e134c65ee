#!/usr/bin/env bash
# Builds Ilme's Debian package with CPack and prints its path.
#   scripts/package.sh           build/ (as scripts/build.sh), then build/ilme_VERSION_ARCH.deb
#   scripts/package.sh --check   the same, then checks the package on this machine (root, or sudo):
#     - its Depends name every package that owns a library `ilme` loads (ldd of the installed
#       binary, and the Qt plugins it loads at run time), so it runs on a clean Debian 12;
#     - it installs with apt (which pulls in what Depends names), and the installed `ilme demo`
#       runs in an empty folder with no source or build tree reachable (PATH and the working
#       folder are elsewhere, and no file of the package names them);
#     - it uninstalls leaving no file behind.
# An `ilme` package already installed is replaced by this one and removed at the end.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
check=0
case "${1:-}" in
  "") ;;
  --check) check=1 ;;
  *) echo "usage: scripts/package.sh [--check]" >&2; exit 2 ;;
esac
build="${ILME_BUILD_DIR:-$root/build}"
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
(cd "$build" && cpack -G DEB >/dev/null)
deb="$(ls -t "$build"/ilme_*.deb | head -1)"
echo "package: $deb"
dpkg-deb --field "$deb" Package Version Architecture Installed-Size Depends
[ $check -eq 1 ] || exit 0

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
fail() { echo "package check FAILED: $*" >&2; exit 1; }

# 1. Nothing of the source or build tree in any file of the package.
unpacked="$(mktemp -d)"
trap 'rm -rf "$unpacked"' EXIT
dpkg-deb -x "$deb" "$unpacked"
for tree in "$root" "$build"; do
  if hits="$(grep -rlF -- "$tree" "$unpacked")"; then
    fail "files of the package name $tree: ${hits//$unpacked/}"
  fi
done
echo "check: no file of the package names the source or build tree"

# 2. Install it (apt resolves Depends), then look at what the installed binary loads.
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get install -y -q --no-install-recommends "$deb" >/dev/null
trap '$sudo dpkg -r ilme >/dev/null 2>&1 || true; rm -rf "$unpacked"' EXIT
[ -x /usr/bin/ilme ] || fail "/usr/bin/ilme is not installed"
depends="$(dpkg-deb --field "$deb" Depends | tr ',' '\n' | sed 's/[(|].*//; s/ //g' | sort -u)"
# Every package Depends pulls in, recursively (what a clean machine would get).
closure="$(apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts \
  --no-breaks --no-replaces --no-enhances $depends 2>/dev/null |
  sed -n 's/^ *|\{0,1\}\(Pre\)\{0,1\}Depends: *<\{0,1\}\([^>:]*\).*/\2/p; s/^\([a-z0-9][^ :]*\)$/\1/p' |
  sort -u)"
libs="$(ldd /usr/bin/ilme | awk '/=> \//{print $3}')"
plugins="$(ls /usr/lib/*/qt6/plugins/platforms/libqxcb.so /usr/lib/*/qt6/plugins/platforms/libqoffscreen.so \
  /usr/lib/*/qt6/plugins/multimedia/*.so 2>/dev/null || true)"
missing=()
# The package owning a file, whichever of its names (merged /usr: /lib and /usr/lib) dpkg knows.
owner_of() {
  local f="$1" real
  real="$(readlink -f "$f")"
  for p in "$f" "$real" "${f#/usr}" "${real#/usr}" "/usr$f" "/usr$real"; do
    dpkg -S "$p" 2>/dev/null | head -1 | cut -d: -f1 && return 0
  done
  return 0
}
for f in $libs $plugins; do
  owner="$(owner_of "$f")"
  [ -z "$owner" ] && fail "$f (loaded by ilme) belongs to no package"
  grep -qx "$owner" <<<"$closure" || missing+=("$owner ($f)")
done
[ ${#missing[@]} -eq 0 ] || fail "Depends does not pull in: ${missing[*]}"
echo "check: the $(wc -w <<<"$libs") libraries ilme links and its Qt plugins come from packages Depends pulls in"

# 3. The installed ilme runs the demo with no tree of ours in reach.
demo="$(mktemp -d)"
(cd "$demo" && env -i HOME="$demo" PATH=/usr/bin:/bin QT_QPA_PLATFORM=offscreen \
  ilme demo -o "$demo/out" >"$demo/demo.log" 2>&1) || { tail -20 "$demo/demo.log"; fail "ilme demo"; }
tail -3 "$demo/demo.log"
[ -f "$demo/out/out/demo.glb" ] && [ -f "$demo/out/out/demo.ilmeanim" ] || fail "ilme demo did not write out/demo.glb and out/demo.ilmeanim"
echo "check: /usr/bin/ilme demo ran from $(dpkg-query -W -f='${Package} ${Version}' ilme) in an empty folder"
ilme --help >/dev/null && man -w ilme >/dev/null && echo "check: ilme --help and man ilme"
rm -rf "$demo"

# 4. Uninstall: every file the package installed is gone.
files="$(dpkg -L ilme | while read -r f; do if [ -f "$f" ]; then echo "$f"; fi; done)"
$sudo dpkg -r ilme >/dev/null
left=()
for f in $files; do if [ -e "$f" ]; then left+=("$f"); fi; done
[ ${#left[@]} -eq 0 ] || fail "left behind after dpkg -r: ${left[*]}"
echo "check: dpkg -r removed all $(wc -w <<<"$files") files"
echo "package check passed: $deb"
