#!/usr/bin/env bash
# Install everything hrl_search needs and build the workspace, idempotently.
#
#   scripts/setup.sh [--force] [--quiet]
#
# 1. Debian packages (cmake, a C/C++ compiler, git; iproute2 for the network-namespace test)
#    via apt-get, only if missing.
# 2. A virtual environment in ros_ws/venv with the pinned packages of ros_ws/requirements.txt:
#    ROS 2 Jazzy from the ros-jazzy-* wheels, colcon, pybullet, OpenCV, numpy, test tools.
#    With a real ROS 2 Jazzy install (/opt/ros/jazzy, or ROS_DISTRO=jazzy sourced), the venv
#    sees that install's packages and only the non-ROS packages are installed into it.
# 3. A CMake path fix: the wheels' *.cmake exports name their build image's paths.
# 4. colcon build of every package into ros_ws/install (the venv gets a COLCON_IGNORE, so a
#    workspace crawling the clone finds only the packages of src/ and sim/).
# Each step is skipped when a stamp says its inputs have not changed, so a second run takes
# a few seconds and prints nothing. --force redoes every step; --quiet prints only errors.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
WS="$ROOT/ros_ws"
VENV="$WS/venv"
FORCE=0
QUIET=0
for arg in "$@"; do
  case "$arg" in
    --force) FORCE=1 ;;
    --quiet) QUIET=1 ;;
    -h|--help) sed -n '2,15p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "setup.sh: unknown option '$arg' (try --help)" >&2; exit 2 ;;
  esac
done

DID_WORK=0
say() { DID_WORK=1; ((QUIET)) || echo "[setup] $*"; }
die() { echo "[setup] error: $*" >&2; exit 1; }

ros_mode() {
  if [[ -d /opt/ros/jazzy || "${ROS_DISTRO:-}" == jazzy ]]; then echo system; else echo wheels; fi
}

# The build inputs: file names of every package (a new module needs a rebuild) and the
# contents of the files that shape the build; Python sources are symlinked, not copied.
source_digest() {
  local files
  files=$(cd "$ROOT" && find src sim -type f -not -path '*/__pycache__/*' -not -name '*.pyc' \
            -not -path '*.egg-info/*' | LC_ALL=C sort)
  { echo "$files"
    (cd "$ROOT" && grep -E '(package\.xml|setup\.py|setup\.cfg|CMakeLists\.txt|\.msg|\.srv)$' \
       <<<"$files" | xargs cat)
  } | sha256sum | cut -d' ' -f1
}

# stamp_ok NAME DIGEST DIR: true when DIR/.hrl_stamp_NAME holds DIGEST (and --force not given).
stamp_ok() { ((FORCE == 0)) && [[ -f "$3/.hrl_stamp_$1" && "$(cat "$3/.hrl_stamp_$1")" == "$2" ]]; }
stamp_set() { echo "$2" > "$3/.hrl_stamp_$1"; }

install_debian_packages() {
  local missing=()
  command -v cmake >/dev/null || missing+=(cmake)
  command -v g++ >/dev/null || missing+=(g++)
  command -v make >/dev/null || missing+=(make)
  command -v git >/dev/null || missing+=(git)
  command -v ip >/dev/null || missing+=(iproute2)  # tests/test_netns_system.py
  ((${#missing[@]})) || return 0
  say "installing Debian packages: ${missing[*]}"
  local sudo=()
  ((EUID == 0)) || sudo=(sudo)
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq "${missing[@]}" >/dev/null
}

pick_python() {
  local candidate
  for candidate in "${HRL_PYTHON:-}" python3.11 python3.12 python3; do
    [[ -n "$candidate" ]] && command -v "$candidate" >/dev/null || continue
    if "$candidate" -c 'import sys; sys.exit(sys.version_info[:2] not in ((3, 11), (3, 12)))'; then
      echo "$candidate"; return 0
    fi
  done
  die "ROS 2 Jazzy wheels need CPython 3.11 or 3.12; none found (set HRL_PYTHON)"
}

make_venv() {
  [[ -x "$VENV/bin/python" ]] && return 0
  local python
  python=$(pick_python)
  say "creating virtual environment ros_ws/venv with $($python --version)"
  if [[ $(ros_mode) == system ]]; then
    "$python" -m venv --system-site-packages "$VENV"
  else
    "$python" -m venv "$VENV"
  fi
}

# The venv holds about a hundred package.xml files (the ROS wheels' share/): an outer
# workspace that crawls this clone must not find them. colcon marks build/, install/ and
# log/ itself.
hide_venv_from_colcon() {
  [[ -f "$VENV/COLCON_IGNORE" ]] || : > "$VENV/COLCON_IGNORE"
}

install_python_packages() {
  local requirements="$WS/requirements.txt" digest
  [[ $(ros_mode) == system ]] && requirements="$WS/requirements-system-ros.txt"
  digest=$(cat "$requirements" | sha256sum | cut -d' ' -f1)
  stamp_ok pip "$digest" "$VENV" && return 0
  say "installing pinned Python packages from ${requirements#"$ROOT"/} (first time: a few minutes)"
  local log="$VENV/pip-install.log"
  if ! "$VENV/bin/python" -m pip install --disable-pip-version-check -r "$requirements" \
       >"$log" 2>&1; then
    grep -v '^WARNING: Location' "$log" | tail -30 >&2
    die "pip install failed; full log: ${log#"$ROOT"/}"
  fi
  stamp_set pip "$digest" "$VENV"
}

# The wheels were built in a manylinux image at /opt/python/cp311-cp311; their CMake exports
# name that image's include and numpy paths, and CMake refuses to generate with them.
fix_wheel_cmake_paths() {
  [[ $(ros_mode) == wheels ]] || return 0
  local include site_packages version files
  include=$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')
  site_packages=$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
  version=$("$VENV/bin/python" -c 'import sys; print("%d.%d" % sys.version_info[:2])')
  local tag="cp${version/./}-cp${version/./}"
  mapfile -t files < <(grep -rlF "/opt/python/$tag" "$VENV/share" --include='*.cmake' 2>/dev/null || true)
  ((${#files[@]})) || return 0
  say "fixing wheel build paths in ${#files[@]} CMake export files"
  sed -i \
    -e "s#/opt/python/$tag/include/python$version#$include#g" \
    -e "s#/opt/python/$tag/lib/python$version/site-packages#$site_packages#g" \
    "${files[@]}"
}

activate_ros() {
  # shellcheck disable=SC1091
  if [[ $(ros_mode) == system && -f /opt/ros/jazzy/setup.bash ]]; then
    set +u; source /opt/ros/jazzy/setup.bash; set -u
  fi
  set +u; source "$VENV/bin/activate"; set -u
  export AMENT_PREFIX_PATH="$VENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
  export CMAKE_PREFIX_PATH="$VENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
}

build_workspace() {
  local digest
  digest=$(source_digest)
  stamp_ok build "$digest" "$WS/install" && [[ -f "$WS/install/setup.bash" ]] && return 0
  say "building the workspace with colcon (ros_ws/build, ros_ws/install)"
  activate_ros
  local log="$WS/log/setup-build.log"
  mkdir -p "$WS/log"
  if ! (cd "$ROOT" && colcon --log-base "$WS/log" build \
          --base-paths src sim \
          --build-base "$WS/build" --install-base "$WS/install" \
          --symlink-install \
          --cmake-args -DBUILD_TESTING=OFF -DPython3_EXECUTABLE="$VENV/bin/python" \
          --event-handlers console_direct- >"$log" 2>&1); then
    tail -40 "$log" >&2
    die "colcon build failed; full log: ${log#"$ROOT"/}"
  fi
  stamp_set build "$digest" "$WS/install"
}

main() {
  install_debian_packages
  make_venv
  hide_venv_from_colcon
  install_python_packages
  fix_wheel_cmake_paths
  build_workspace
  ((DID_WORK)) && say "ready: ros_ws/install ($(ros_mode) ROS 2 Jazzy)"
  return 0
}

main
