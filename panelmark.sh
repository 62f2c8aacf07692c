#!/usr/bin/env bash
# Panelmark set-up, build, demo and tests on Debian 12.
#   ./panelmark.sh demo   install what is missing, build, run the demo
#   ./panelmark.sh test   install what is missing, build, run every test through ctest
#   ./panelmark.sh build  install what is missing and build only
# Environment: BUILD_DIR (default build), PANELMARK_SANITIZE=1 for an ASan+UBSan build,
# JOBS (default: number of cores).
set -euo pipefail
cd "$(dirname "$0")"

# Debian 12 packages only; nothing is downloaded from anywhere else.
PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config
  libopencv-dev libeigen3-dev libsqlite3-dev sqlite3 nlohmann-json3-dev
  libgtest-dev googletest libbenchmark-dev
  opencv-doc
  qt6-base-dev libqt6opengl6-dev qt6-charts-dev qt6-tools-dev qt6-tools-dev-tools qt6-l10n-tools
  libvtk9-dev libgl-dev
  xvfb xauth libgl1-mesa-dri x11-apps imagemagick
)

log() { printf '[panelmark] %s\n' "$*" >&2; }

install_missing() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
      missing+=("$p")
    fi
  done
  if ((${#missing[@]} == 0)); then
    return 0
  fi
  log "installing missing Debian packages: ${missing[*]}"
  local sudo=()
  if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null || { log "need root (or sudo) to install: ${missing[*]}"; exit 1; }
    sudo=(sudo)
  fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo[@]}" apt-get update -qq
  "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# The real-image calibration tests read opencv-doc's stereo pairs. Slim Debian images tell dpkg
# not to install /usr/share/doc/* (a path-exclude in /etc/dpkg/dpkg.cfg.d/): the package is then
# "installed" without them and those tests skip. Say so instead of letting them skip silently.
check_test_data() {
  local f=/usr/share/doc/opencv-doc/examples/data/left01.jpg
  if [[ ! -f $f ]]; then
    log "warning: $f is missing although opencv-doc is installed (a dpkg path-exclude for"
    log "  /usr/share/doc?): the real-data calibration tests will be skipped. Remove the exclude"
    log "  and run: apt-get install --reinstall opencv-doc"
  fi
}

BUILD_DIR=${BUILD_DIR:-build}
# ccache keys on paths relative to the checkout, so a clean clone elsewhere reuses the cache.
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-true}
# The engine is built with a precompiled header; ccache caches such compilations only with these.
export CCACHE_SLOPPINESS=${CCACHE_SLOPPINESS:-pch_defines,time_macros,include_file_mtime,include_file_ctime}
JOBS=${JOBS:-$(nproc)}

configure_and_build() {
  local args=(-G Ninja -DCMAKE_BUILD_TYPE=Release)
  [[ ${PANELMARK_SANITIZE:-0} == 1 ]] && args+=(-DPANELMARK_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo)
  if [[ ! -f $BUILD_DIR/CMakeCache.txt ]]; then
    log "configuring $BUILD_DIR"
    cmake -S . -B "$BUILD_DIR" "${args[@]}" >&2
  fi
  log "building ($JOBS jobs)"
  cmake --build "$BUILD_DIR" -j "$JOBS" >&2
}

cmd=${1:-}
shift || true
case "$cmd" in
  build)
    install_missing
    configure_and_build
    ;;
  demo)
    install_missing
    configure_and_build
    # With a display the demo ends in the station window; without one it stays headless.
    gui=()
    if [[ -n ${DISPLAY:-} && -x $BUILD_DIR/bin/panelmark-gui ]]; then gui=(--gui); fi
    exec "$BUILD_DIR/bin/panelmark" demo "${gui[@]}" "$@"
    ;;
  test)
    install_missing
    check_test_data
    configure_and_build
    log "running tests"
    cd "$BUILD_DIR"
    if [[ -z ${DISPLAY:-} ]]; then
      # GUI tests need an X server: a private Xvfb for this run (Mesa llvmpipe renders GL).
      xvfb-run -a -s "-screen 0 1600x1200x24" ctest --output-on-failure -j "$JOBS" "$@"
    else
      ctest --output-on-failure -j "$JOBS" "$@"
    fi
    ;;
  *)
    echo "usage: $0 demo|test|build" >&2
    exit 2
    ;;
esac
