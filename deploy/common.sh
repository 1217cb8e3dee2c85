# Shared by deploy/*.sh: paths and the build step.
MAPLESS_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
MAPLESS_BUILD="${MAPLESS_BUILD:-$MAPLESS_ROOT/build}"

# Configures (once) and builds everything with every core.
mapless_build() {
  local generator=()
  if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
  if [ ! -f "$MAPLESS_BUILD/CMakeCache.txt" ]; then
    cmake -S "$MAPLESS_ROOT" -B "$MAPLESS_BUILD" "${generator[@]}" -DCMAKE_BUILD_TYPE="${MAPLESS_BUILD_TYPE:-Release}" "$@"
  fi
  cmake --build "$MAPLESS_BUILD" -j "$(nproc)"
}
