#!/usr/bin/env bash
# Installs the Debian 12 packages mapless builds against, only those that are missing.
# Idempotent; needs root (or sudo) only when something is missing.
# --aarch64: also the cross compiler, qemu-user and the arm64 libraries of the agent
# (deploy/build-aarch64.sh), with arm64 added to dpkg's architectures.
set -euo pipefail

packages=(
  cmake g++ ninja-build pkg-config
  libfastrtps-dev libfastcdr-dev fastddsgen   # DDS middleware and its IDL code generator
  libeigen3-dev                               # linear algebra for the MLP / PPO learner
  libprotobuf-dev protobuf-compiler           # config, checkpoint and record schemas
  libgtest-dev libgmock-dev                   # unit and behaviour tests
  libbenchmark-dev                            # benchmarks
  libpng-dev                                  # PNG maps and rendered pictures
  libyaml-cpp-dev                             # ROS map_server YAML map files
  libcli11-dev                                # command lines (header-only)
  nlohmann-json3-dev                          # JSON written and read by the CLI and the benchmarks
  clang-14 libclang-rt-14-dev                 # fuzz targets (libFuzzer) and sanitizer builds
  openssl                                     # DDS Security certificates (deploy/security)
  jq                                          # JSON figures into tables (deploy/sweeps/general.sh)
  systemd                                     # systemd-analyze verify of the robot's unit file
  gnuplot-nox                                 # plots of the measured results (deploy/plots.sh)
  nodejs                                      # tests with readers and clients we did not write (tests/node)
  libwebsocketpp-dev libasio-dev              # mapless-view's WebSocket and HTTP server (header-only)
  zlib1g-dev                                  # CRC32 of MCAP recordings
  chromium                                    # the view's page tested in a headless browser
  cyclonedds-dev cyclonedds-tools             # another DDS implementation in the interoperability test
  pybind11-dev python3-dev python3-numpy      # the Python module (python/) and its numpy arrays
  python3-onnx                                # ONNX's checker, on the models of mapless export --onnx
  python3-torch libopenblas0-pthread          # the PyTorch PPO example (examples/python), torch on OpenBLAS
)
cross=no
if [ "${1:-}" = "--aarch64" ]; then
  cross=yes
  packages+=(
    g++-aarch64-linux-gnu qemu-user-static      # cross compiler; user-mode emulation for the tests
    libfastrtps-dev:arm64 libfastcdr-dev:arm64 libprotobuf-dev:arm64
    libgtest-dev:arm64 libgmock-dev:arm64       # the agent's tests, cross-built
  )
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# npm comes with some Node.js packages (NodeSource's) and separately with Debian's.
command -v npm >/dev/null || missing+=(npm)

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
else
  echo "install-deps: installing ${missing[*]}"
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
    sudo_cmd=(sudo)
  fi
  export DEBIAN_FRONTEND=noninteractive
  if [ "$cross" = yes ] && ! dpkg --print-foreign-architectures | grep -qx arm64; then
    "${sudo_cmd[@]}" dpkg --add-architecture arm64
  fi
  "${sudo_cmd[@]}" apt-get update -q
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# The Node.js test clients (tests/node): the versions pinned by package-lock.json, installed again
# only when the lock file changed since the last install.
node_dir="$(cd "$(dirname "$0")/.." && pwd)/tests/node"
if [ ! -f "$node_dir/node_modules/.package-lock.json" ] || [ "$node_dir/package-lock.json" -nt "$node_dir/node_modules/.package-lock.json" ]; then
  echo "install-deps: npm ci in tests/node"
  # --ignore-scripts: onnxruntime-node's install script would fetch GPU builds from outside npm;
  # its CPU build is in the package.
  (cd "$node_dir" && npm ci --ignore-scripts --no-audit --no-fund --loglevel=error)
else
  echo "install-deps: tests/node modules present"
fi
