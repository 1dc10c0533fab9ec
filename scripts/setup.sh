#!/usr/bin/env bash
# Installs the Debian 12 packages CTRGuide needs. Idempotent; safe to re-run.
# As root it calls apt-get directly; otherwise through sudo (without root or sudo, ask an
# administrator to install the packages listed below, then run scripts/build.sh).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev            # kinematics, everywhere
  libyaml-cpp-dev          # robot, scene and haptics configuration files
  libcli11-dev             # the ctrguide command line
  libgtest-dev libgmock-dev libbenchmark-dev
  libassimp-dev            # mesh loading (STL, OBJ, PLY)
  libmatio-dev             # MATLAB MAT files (v5, v7.3): face-vertex structs as meshes
  libnanoflann-dev         # 3-d tree over the anatomy vertices
  libfcl-dev               # exact mesh distance, test reference
  libopenvdb-dev libtbb-dev  # procedural ventricles (volume to mesh), parallel loops
  libnlopt-cxx-dev         # inverse kinematics optimisers
  libxxhash-dev            # roadmap file checksums
  libopenmpi-dev openmpi-bin  # distributed roadmap builds
  libboost-dev             # Boost.Asio serial port, lock-free queues
  libboost-graph-dev       # bench_planner only: boost::astar_search as the reference timing
  libboost-iostreams-dev   # required by OpenVDB's CMake package (not a dependency of libopenvdb-dev)
  socat                    # out-of-process pseudo-terminal pairs for device tests
  clang-14 libfuzzer-14-dev  # the fuzz stage: libFuzzer harnesses with ASan+UBSan (preset fuzz)
  libosmesa6-dev           # off-screen OpenGL 3.3 core (llvmpipe): pictures without a display
  libglfw3-dev             # the desktop window's GL context and input
  libopencv-core-dev libopencv-imgproc-dev  # images for the renderer: PNG, text atlas, SSIM
  libopencv-imgcodecs-dev libopencv-videoio-dev  # PNG files; MP4 videos (FFmpeg backend)
  libimgui-dev             # the window's panels (Dear ImGui, GLFW + OpenGL 3 backends)
  xvfb xdotool             # window tests on a virtual X display, with synthetic key presses
  gnuplot-nox              # the study's box plots (pngcairo terminal, from a generated script)
  strace                   # app_install: proves an installed ctrguide never touches the source tree
  ccache                   # compiler cache shared by every clone on the machine (CMake: CTR_CCACHE)
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "setup: not root and no sudo; install these packages first: ${missing[*]}" >&2
    exit 1
  fi
fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get -o DPkg::Lock::Timeout=600 update -qq
$SUDO apt-get -o DPkg::Lock::Timeout=600 install -y -q --no-install-recommends "${missing[@]}"
