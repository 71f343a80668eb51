#!/usr/bin/env bash
# Installs the Debian 12 packages Persona Studio needs to build, test and run.
# Idempotent: only packages that are missing are installed; nothing is downloaded
# outside Debian's archive and the npm registry.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git ccache file
  # engine
  libeigen3-dev libpcl-dev libopencv-dev libopenmesh-dev nlohmann-json3-dev
  libcli11-dev libtbb-dev libsqlite3-dev libpng-dev libjpeg-dev zlib1g-dev libtinygltf-dev
  # studio (Qt6 widgets + VTK) and its GUI tests under a real X server
  qt6-base-dev libvtk9-dev xvfb xauth libgl1-mesa-dri
  # the studio's Training charts: Qt Charts needs Qt6OpenGL's CMake files, which its Debian
  # -dev package does not pull in
  qt6-charts-dev libqt6opengl6-dev
  # tracker plugin (face-api runs on Node) and the real test video
  nodejs npm opencv-doc
  # fuzz targets (packaging/fuzz.sh): clang with libFuzzer and the sanitizer runtimes, which
  # clang only recommends
  clang libclang-rt-dev
  # the formatting check in .ci/run (packaging/check-format.sh)
  clang-format
  # the Debian package check (packaging/check-deb.sh: dpkg-shlibdeps, JSON checks)
  dpkg-dev python3
  # independent reference numerics used to regenerate stored test data
  python3-numpy python3-sklearn
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# node/npm may come from elsewhere on a developer machine; accept any working pair.
if command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1; then
  filtered=()
  for p in "${missing[@]}"; do
    case "$p" in nodejs|npm) ;; *) filtered+=("$p") ;; esac
  done
  missing=("${filtered[@]+"${filtered[@]}"}")
fi

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all Debian packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
