# Shared by scripts/run and scripts/test: install what is missing, configure and build.
# Idempotent and non-interactive. Source it; do not run it.
set -euo pipefail
LDV_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
LDV_BUILD_DIR="${LDV_BUILD_DIR:-$LDV_ROOT/build}"
LDV_JOBS="${LDV_JOBS:-$(nproc)}"

LDV_PACKAGES=(
  build-essential cmake ninja-build pkg-config ccache git clang clang-format
  libeigen3-dev libopencv-dev libceres-dev libgoogle-glog-dev
  libimgui-dev libglfw3-dev libgl-dev libgl1-mesa-dev libstb-dev
  portaudio19-dev libsndfile1-dev nlohmann-json3-dev libspdlog-dev libfmt-dev libcli11-dev
  libgtest-dev libgmock-dev googletest
  xvfb xauth mesa-utils libgl1-mesa-dri espeak-ng sox libclang-rt-14-dev
)

ldv_log() { printf '[ldv] %s\n' "$*" >&2; }

ldv_install_deps() {
  local missing=()
  for p in "${LDV_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    ldv_log "all ${#LDV_PACKAGES[@]} packages present"
    return 0
  fi
  ldv_log "installing: ${missing[*]}"
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo -n"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

ldv_configure_and_build() {
  local extra=("$@")
  local gen=()
  command -v ninja >/dev/null && gen=(-G Ninja)
  if [ -f "$LDV_BUILD_DIR/CMakeCache.txt" ] && ! grep -q "CMAKE_GENERATOR:INTERNAL=${gen[1]:-Unix Makefiles}" "$LDV_BUILD_DIR/CMakeCache.txt"; then
    rm -rf "$LDV_BUILD_DIR"
  fi
  local werror=OFF
  [ "${CI:-}" = "true" ] && werror=ON
  cmake -S "$LDV_ROOT" -B "$LDV_BUILD_DIR" "${gen[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DLDV_WERROR="$werror" "${extra[@]}" >/dev/null
  # LDV_BUILD_TARGETS (space-separated): build only these (a sanitizer run of a few suites).
  local targets=()
  [ -n "${LDV_BUILD_TARGETS:-}" ] && targets=(--target $LDV_BUILD_TARGETS)
  cmake --build "$LDV_BUILD_DIR" -j "$LDV_JOBS" "${targets[@]}"
}
