#!/usr/bin/env bash
# Installs the Debian 12 packages kiln builds and tests with (see docs/building.md).
# Idempotent: when every package is present it checks and exits in well under a second.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libembree-dev libtbb-dev libopenimageio-dev openimageio-tools libopenexr-dev libopenmesh-dev
  libcgal-dev libeigen3-dev libglm-dev libtinygltf-dev libstb-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libbenchmark-dev libegl-dev libegl1-mesa-dev libgl1-mesa-dri libgl-dev libepoxy-dev
  libglfw3-dev libtinyobjloader-dev xvfb
)

installed() { dpkg-query -W -f='${db:Status-Status}' "$1" 2>/dev/null | grep -qx installed; }

missing=()
while read -r name status; do
  [ "$status" = "installed" ] || missing+=("$name")
done < <(dpkg-query -W -f='${Package} ${db:Status-Status}\n' "${packages[@]}" 2>/dev/null || true)
# dpkg-query prints nothing for packages it has never heard of: add those too.
for p in "${packages[@]}"; do
  installed "$p" || { [[ " ${missing[*]-} " == *" $p "* ]] || missing+=("$p"); }
done

# Root runs apt itself, anyone else through sudo where there is one.
sudo=""
if [ "$(id -u)" -ne 0 ] && command -v sudo >/dev/null; then sudo="sudo"; fi
can_apt() { [ "$(id -u)" -eq 0 ] || [ -n "$sudo" ]; }
export DEBIAN_FRONTEND=noninteractive

# Test tools, which the build does not need; without them (no network, no npm, no root) the tests that use
# them skip and say why:
# - Debian's chromium, which draws examples/threejs headless (tests/cli/threejs_test.py);
# - from npm, into .test-tools/ (git-ignored): Khronos's glTF validator, which a test runs on scene.glb,
#   and three.js, which examples/threejs imports (pinned: the page and its test are checked against it).
test_tools() {
  local root dir
  root="$(cd "$(dirname "$0")/.." && pwd)"
  dir="$root/.test-tools"
  if ! installed chromium; then
    echo "install-deps: installing chromium (Debian) for the three.js test" >&2
    if can_apt; then
      { $sudo apt-get update -qq && $sudo apt-get install -y -qq --no-install-recommends chromium >/dev/null; } ||
        echo "install-deps: apt could not install chromium: the three.js test will skip" >&2
    else
      echo "install-deps: not root (no sudo): the three.js test will skip" >&2
    fi
  fi
  npm_tool "$dir" gltf-validator 2.0.0-dev.3.10 "the glTF validator test"
  npm_tool "$dir" three 0.187.0 "the three.js test"
}

# npm_tool DIR NAME VERSION WHAT: installs NAME@VERSION into DIR/node_modules unless that version is there.
npm_tool() {
  grep -qs "\"version\": \"$3\"" "$1/node_modules/$2/package.json" && return 0
  command -v npm >/dev/null || { echo "install-deps: no npm: $4 will skip" >&2; return 0; }
  echo "install-deps: installing $2@$3 (npm) into .test-tools/" >&2
  npm install --silent --no-audit --no-fund --save-exact --prefix "$1" "$2@$3" >/dev/null 2>&1 ||
    echo "install-deps: npm could not install $2: $4 will skip" >&2
}

if [ ${#missing[@]} -eq 0 ]; then
  test_tools
  exit 0
fi

echo "install-deps: installing ${#missing[@]} missing Debian package(s): ${missing[*]}" >&2
can_apt || { echo "install-deps: missing packages and not root (no sudo): ${missing[*]}" >&2; exit 1; }
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
test_tools
echo "install-deps: done" >&2
