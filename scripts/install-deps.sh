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

missing=()
while read -r name status; do
  [ "$status" = "installed" ] || missing+=("$name")
done < <(dpkg-query -W -f='${Package} ${db:Status-Status}\n' "${packages[@]}" 2>/dev/null || true)
# dpkg-query prints nothing for packages it has never heard of: add those too.
for p in "${packages[@]}"; do
  dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null | grep -qx installed || {
    [[ " ${missing[*]-} " == *" $p "* ]] || missing+=("$p"); }
done

# Test tools from npm, into .test-tools/ (git-ignored): Khronos's glTF validator, which a test runs on
# scene.glb. Without npm or a network the test skips and says why.
test_tools() {
  local root dir
  root="$(cd "$(dirname "$0")/.." && pwd)"
  dir="$root/.test-tools"
  [ -f "$dir/node_modules/gltf-validator/package.json" ] && return 0
  command -v npm >/dev/null || { echo "install-deps: no npm: the glTF validator test will skip" >&2; return 0; }
  echo "install-deps: installing the glTF validator (npm) into .test-tools/" >&2
  npm install --silent --no-audit --no-fund --prefix "$dir" gltf-validator@2.0.0-dev.3.10 >/dev/null 2>&1 ||
    echo "install-deps: npm could not install gltf-validator: its test will skip" >&2
}

if [ ${#missing[@]} -eq 0 ]; then
  test_tools
  exit 0
fi

echo "install-deps: installing ${#missing[@]} missing Debian package(s): ${missing[*]}" >&2
sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: missing packages and not root (no sudo): ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
test_tools
echo "install-deps: done" >&2
