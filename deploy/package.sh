#!/usr/bin/env bash
# Debian packages of mapless, with CPack: mapless (amd64: every program, the core libraries and
# their CMake package config, profiles, experiments, policies, maps, the systemd unit, the docs) and
# mapless-agent (amd64 and arm64: the agent, its profiles, unit and environment file), into dist/.
# The amd64 build is portable (build-package/, MAPLESS_NATIVE=OFF: no -march=native), unlike the
# development build; the arm64 agent is the cross build of deploy/build-aarch64.sh.
#   --no-arm64   only the amd64 packages
# A robot is then set up with: apt install ./mapless-agent_VERSION_arm64.deb
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
arm64=yes
for a in "$@"; do
  case "$a" in
    --no-arm64) arm64=no ;;
    *) echo "package: unknown option '$a' (usage: deploy/package.sh [--no-arm64])" >&2; exit 2 ;;
  esac
done
"$MAPLESS_ROOT/deploy/install-deps.sh"
dist="$MAPLESS_ROOT/dist"
pbuild="$MAPLESS_ROOT/build-package"
mkdir -p "$dist"
generator=()
if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
cmake -S "$MAPLESS_ROOT" -B "$pbuild" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DMAPLESS_NATIVE=OFF -DBUILD_TESTING=OFF > /dev/null
cmake --build "$pbuild" -j "$(nproc)"
(cd "$pbuild" && cpack -G DEB -B "$pbuild/packages")
cp "$pbuild"/packages/*.deb "$dist/"
if [ "$arm64" = yes ]; then
  "$MAPLESS_ROOT/deploy/build-aarch64.sh" --package
  cp "$MAPLESS_ROOT"/build-aarch64/packages/*.deb "$dist/"
fi
echo "package: in $dist:" && ls -l "$dist"/*.deb
