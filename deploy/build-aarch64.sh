#!/usr/bin/env bash
# Cross-builds the agent alone (MAPLESS_AGENT_ONLY: no simulator, trainer, benchmarks or test
# tools) for a 64-bit Arm board, from a fresh Debian 12: installs the cross packages, configures
# build-aarch64/ beside build/ with deploy/toolchains/aarch64-linux-gnu.cmake, builds, and writes
# a stripped bin/mapless-agent.stripped.
#   --test     then runs the cross-built tests under qemu-aarch64-static: the agent's unit tests,
#              and, when build/ has a native build, an episode with the aarch64 agent in the team;
#              and makes the arm64 mapless-agent package and checks its architecture and contents.
#   --package  makes the arm64 mapless-agent package (build-aarch64/packages/, deploy/package.sh).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
run_tests=no
package=no
for a in "$@"; do
  case "$a" in
    --test) run_tests=yes; package=yes ;;
    --package) package=yes ;;
    *) echo "build-aarch64: unknown option '$a' (usage: build-aarch64.sh [--test] [--package])" >&2; exit 2 ;;
  esac
done
"$MAPLESS_ROOT/deploy/install-deps.sh" --aarch64
xbuild="${MAPLESS_AARCH64_BUILD:-$(dirname "$MAPLESS_BUILD")/build-aarch64}"
generator=()
if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
host_bin=()
if [ -x "$MAPLESS_BUILD/bin/mapless-sim" ]; then host_bin=(-DMAPLESS_HOST_BIN="$MAPLESS_BUILD/bin"); fi
cmake -S "$MAPLESS_ROOT" -B "$xbuild" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_TOOLCHAIN_FILE="$MAPLESS_ROOT/deploy/toolchains/aarch64-linux-gnu.cmake" -DMAPLESS_AGENT_ONLY=ON \
  "${host_bin[@]}" > "$xbuild.configure.log" || { cat "$xbuild.configure.log"; exit 1; }
cmake --build "$xbuild" -j "$(nproc)"
aarch64-linux-gnu-strip -o "$xbuild/bin/mapless-agent.stripped" "$xbuild/bin/mapless-agent"
echo "build-aarch64: $(file -b "$xbuild/bin/mapless-agent" | cut -d, -f1-2)"
echo "build-aarch64: mapless-agent $(stat -c %s "$xbuild/bin/mapless-agent.stripped") bytes stripped, in $xbuild/bin"
if [ "$run_tests" = yes ]; then
  (cd "$xbuild" && ctest --output-on-failure -j "$(nproc)")
  echo "build-aarch64: the cross-built tests passed under qemu-aarch64-static"
fi
if [ "$package" = yes ]; then
  rm -rf "$xbuild/packages"
  (cd "$xbuild" && cpack -G DEB -B "$xbuild/packages" > "$xbuild/cpack.log" 2>&1) || { cat "$xbuild/cpack.log"; exit 1; }
  deb="$(ls "$xbuild"/packages/mapless-agent_*_arm64.deb)"
  contents="$(dpkg-deb -c "$deb" | awk '{print $6}')"
  for p in ./usr/bin/mapless-agent ./usr/lib/systemd/system/mapless-agent@.service ./usr/share/mapless/deploy/profiles/udp_loopback.xml; do
    grep -qxF "$p" <<<"$contents" || { echo "build-aarch64: $deb lacks $p" >&2; exit 1; }
  done
  [ "$(dpkg-deb -f "$deb" Architecture)" = arm64 ] || { echo "build-aarch64: $deb is not arm64" >&2; exit 1; }
  dpkg-deb --fsys-tarfile "$deb" | tar -xO ./usr/bin/mapless-agent > "$xbuild/packaged-agent"
  file -b "$xbuild/packaged-agent" | grep -q "ARM aarch64" || { echo "build-aarch64: the packaged agent is not an aarch64 binary" >&2; exit 1; }
  echo "build-aarch64: $deb ($(stat -c %s "$deb") bytes): the arm64 agent, its unit and profiles"
fi
