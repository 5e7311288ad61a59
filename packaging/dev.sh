#!/usr/bin/env bash
# skeltrack developer entry point. On a fresh Debian 12 machine:
#   ./packaging/dev.sh run     install deps, build, open the studio on the demo
#   ./packaging/dev.sh test    install deps, build, run every test
# Other subcommands: deps, build, bench, package.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
build_dir="${SKELTRACK_BUILD_DIR:-$root/build}"
jobs="${SKELTRACK_JOBS:-$(nproc)}"

# Every package the build, the tests and the GUI tests need (Debian 12 names);
# python3 for tests/bench/quality_suite.sh's scores.
packages=(
  build-essential cmake ninja-build ccache pkg-config git
  libeigen3-dev libceres-dev libgoogle-glog-dev libgflags-dev
  libtomlplusplus-dev nlohmann-json3-dev libcli11-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-14 clang-format-14 libclang-rt-14-dev
  qtbase5-dev libqt5opengl5-dev libvtk9-dev libvtk9-qt-dev
  xvfb xauth
  dpkg-dev file
  python3
)

sudo_if_needed() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi
}

cmd_deps() {
  local missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" \
      || missing+=("$p")
  done
  if [ "${#missing[@]}" -eq 0 ]; then
    echo "dev.sh: all ${#packages[@]} packages present"
    return 0
  fi
  echo "dev.sh: installing ${missing[*]}"
  # An old or empty package list finds nothing: update first.
  sudo_if_needed apt-get update -qq
  sudo_if_needed env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

configure() {
  local dir="$1"; shift
  local generator=()
  command -v ninja >/dev/null && generator=(-G Ninja)
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    cmake -S "$root" -B "$dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release "$@"
  else
    cmake -S "$root" -B "$dir" "$@" >/dev/null
  fi
}

cmd_build() {
  configure "$build_dir" "$@"
  cmake --build "$build_dir" -j "$jobs"
}

cmd_test() {
  cmd_deps
  cmd_build "$@"
  local runner=()
  # GUI tests need a display; Xvfb gives them a real GL context.
  if [ -z "${DISPLAY:-}" ] && command -v xvfb-run >/dev/null; then
    runner=(xvfb-run -a -s "-screen 0 1920x1080x24")
  fi
  (cd "$build_dir" && "${runner[@]}" ctest --output-on-failure -j "$jobs" --timeout 600)
}

cmd_bench() {
  cmd_deps
  cmd_build
  for b in "$build_dir"/bin/bench/*; do
    [ -x "$b" ] || continue
    echo "== $(basename "$b")"
    if [ "$(basename "$b")" = studio_bench ] && [ -z "${DISPLAY:-}" ]; then
      # The studio needs a display with OpenGL.
      xvfb-run -a -s '-screen 0 1920x1080x24' "$b" --benchmark_min_time=0.2 "$@"
    else
      "$b" --benchmark_min_time=0.2 "$@"
    fi
  done
}

cmd_run() {
  cmd_deps
  cmd_build
  if [ -x "$build_dir/bin/skeltrack-studio" ]; then
    exec "$build_dir/bin/skeltrack-studio" --demo "$@"
  fi
  exec "$build_dir/bin/skeltrack" demo "$@"
}

cmd_package() {
  cmd_deps
  cmd_build
  (cd "$build_dir" && cpack -G DEB)
}

case "${1:-}" in
  deps) shift; cmd_deps "$@" ;;
  build) shift; cmd_deps; cmd_build "$@" ;;
  test) shift; cmd_test "$@" ;;
  bench) shift; cmd_bench "$@" ;;
  run) shift; cmd_run "$@" ;;
  package) shift; cmd_package "$@" ;;
  *)
    echo "usage: $0 {deps|build|test|bench|run|package}" >&2
    exit 2 ;;
esac
