#!/usr/bin/env bash
# The Debian packages and the install, as a user gets them. Modes:
#   build     cpack of this build tree into WORK (the other modes use its packages)
#   contents  both packages' file lists and control fields: what each must and must not hold
#   agent     the agent package unpacked into an empty folder runs an episode against a simulator
#             from the build tree (its own profiles found beside its bin/; loopback UDP)
#   consumer  `cmake --install` of the full component into a prefix; a small outside project
#             (tests/package/consumer) finds the package and links the world library
# usage: package_test.sh MODE BIN SRC BUILD WORK
set -euo pipefail
mode="$1" bin="$2" src="$3" build="$4" work="$5"
pkgs="$work/packages"
case "$mode" in
build)
  rm -rf "$pkgs" && mkdir -p "$pkgs"
  (cd "$build" && cpack -G DEB -B "$pkgs" > "$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; exit 1; }
  ls "$pkgs"/*.deb
  echo "package: built $(ls "$pkgs"/*.deb | wc -l) packages"
  ;;
contents)
  full="$(ls "$pkgs"/mapless_*_amd64.deb)" agent="$(ls "$pkgs"/mapless-agent_*_amd64.deb)"
  dpkg-deb -c "$full" | awk '{print $6}' | sed 's|^\./|/|' > "$work/full.txt"
  dpkg-deb -c "$agent" | awk '{print $6}' | sed 's|^\./|/|' > "$work/agent.txt"
  fail=0
  has() {  # has LIST PATH...
    local list="$1"; shift
    for p in "$@"; do grep -qxF "$p" "$work/$list.txt" || { echo "FAIL: $list package lacks $p"; fail=1; }; done
  }
  has full /usr/bin/mapless /usr/bin/mapless-sim /usr/bin/mapless-agent /usr/bin/mapless-trainer /usr/bin/mapless-view \
    /usr/share/mapless/deploy/profiles/udp_loopback.xml /usr/share/mapless/deploy/profiles/shm.xml \
    /usr/share/mapless/deploy/experiments/reference.pbtxt /usr/share/mapless/deploy/policies/reference/robot0.ckpt \
    /usr/share/mapless/simulator/maps/seed/reference.txt /usr/lib/systemd/system/mapless-agent@.service \
    /usr/share/mapless/deploy/robot/agent.env /usr/lib/cmake/mapless/maplessConfig.cmake \
    /usr/lib/libmapless_simulator.a /usr/include/mapless/simulator/world.hpp /usr/include/mapless/proto/mapless_config.pb.h \
    /usr/share/doc/mapless/README.md /usr/share/doc/mapless/docs/configuration.md \
    /usr/lib/python3/dist-packages/mapless/__init__.py /usr/lib/python3/dist-packages/mapless/spaces.py
  grep -qE '^/usr/lib/python3/dist-packages/mapless/_mapless\.cpython-[0-9]+-.*\.so$' "$work/full.txt" ||
    { echo "FAIL: full package lacks the Python module's core (_mapless)"; fail=1; }
  has agent /usr/bin/mapless-agent /usr/lib/systemd/system/mapless-agent@.service \
    /usr/share/mapless/deploy/robot/agent.env /usr/share/mapless/deploy/profiles/udp_loopback.xml
  # The agent package is the agent alone.
  if grep -vE '/$' "$work/agent.txt" | grep -vE '^/usr/bin/mapless-agent$|^/usr/lib/systemd/system/mapless-agent@\.service$|^/usr/share/mapless/deploy/(profiles/[a-z_]+\.xml|robot/agent\.env)$'; then
    echo "FAIL: the agent package holds more than the agent, its unit, profiles and environment file"; fail=1
  fi
  if grep -E '\.csv$|tfevents|/CMakeFiles' "$work/full.txt"; then echo "FAIL: build or training leftovers in the full package"; fail=1; fi
  # The unit starts the installed agent.
  # Read whole before grep: `grep -q` leaves at its first match, and under pipefail the writer it
  # leaves behind (SIGPIPE) would fail the test at random.
  unit=$(dpkg-deb --fsys-tarfile "$agent" | tar -xO ./usr/lib/systemd/system/mapless-agent@.service)
  grep -q '^ExecStart=/usr/bin/mapless-agent ' <<< "$unit" ||
    { echo "FAIL: the packaged unit does not start /usr/bin/mapless-agent"; fail=1; }
  [ "$(dpkg-deb -f "$agent" Package)" = mapless-agent ] || { echo "FAIL: agent package name"; fail=1; }
  [ "$(dpkg-deb -f "$agent" Architecture)" = amd64 ] || { echo "FAIL: agent package architecture"; fail=1; }
  grep -q libfastrtps2.9 <<< "$(dpkg-deb -f "$agent" Depends)" || { echo "FAIL: the agent package does not depend on Fast DDS"; fail=1; }
  grep -q mapless-agent <<< "$(dpkg-deb -f "$full" Conflicts)" || { echo "FAIL: mapless does not conflict with mapless-agent"; fail=1; }
  [ $fail = 0 ] || exit 1
  echo "package: contents as listed ($(wc -l < "$work/full.txt") paths in mapless, $(wc -l < "$work/agent.txt") in mapless-agent)"
  ;;
agent)
  root="$work/agent_root"
  rm -rf "$root" && mkdir -p "$root"
  dpkg-deb -x "$(ls "$pkgs"/mapless-agent_*_amd64.deb)" "$root"
  domain="${MAPLESS_TEST_DOMAIN:-46}"
  run="$work/agent_run" && rm -rf "$run" && mkdir -p "$run"
  # No MAPLESS_PROFILES: the unpacked agent must find the profiles beside its own bin/.
  env -u MAPLESS_PROFILES "$root/usr/bin/mapless-agent" --config "$src/deploy/experiments/reference.pbtxt" --robot-id 0 \
    --policy "$src/deploy/policies/reference/robot0.ckpt" --greedy --domain "$domain" --verbose > "$run/agent.log" 2>&1 &
  apid=$!
  trap 'kill $apid 2>/dev/null || true' EXIT
  "$bin/mapless-sim" --config "$src/deploy/experiments/reference.pbtxt" --domain "$domain" --episodes 1 > "$run/sim.log" 2>&1 ||
    { cat "$run/sim.log" "$run/agent.log"; exit 1; }
  wait $apid || { echo "FAIL: the packaged agent exited non-zero"; cat "$run/agent.log"; exit 1; }
  trap - EXIT
  grep -E "^mapless-sim: episode 0 .*exploration rate" "$run/sim.log" || { echo "FAIL: no episode"; cat "$run/sim.log"; exit 1; }
  # And those are the profiles it read: with the unpacked copy spoilt, it refuses to start.
  profile="$root/usr/share/mapless/deploy/profiles/udp_loopback.xml"
  cp "$profile" "$work/profile.bak" && echo "not xml" > "$profile"
  if env -u MAPLESS_PROFILES timeout 20 "$root/usr/bin/mapless-agent" --config "$src/deploy/experiments/reference.pbtxt" --robot-id 0 \
      --policy "$src/deploy/policies/reference/robot0.ckpt" --domain "$domain" > "$run/spoilt.log" 2>&1; then
    echo "FAIL: the unpacked agent does not read the profiles beside its bin/"; exit 1
  fi
  cp "$work/profile.bak" "$profile"
  echo "package: the unpacked mapless-agent played an episode against mapless-sim"
  ;;
consumer)
  prefix="$work/prefix"
  rm -rf "$prefix" "$work/consumer_build"
  cmake --install "$build" --prefix "$prefix" --component full > "$work/install.log"
  cmake -S "$src/tests/package/consumer" -B "$work/consumer_build" -DCMAKE_PREFIX_PATH="$prefix" > "$work/consumer_configure.log" 2>&1 ||
    { cat "$work/consumer_configure.log"; exit 1; }
  cmake --build "$work/consumer_build" > "$work/consumer_build.log" 2>&1 || { cat "$work/consumer_build.log"; exit 1; }
  "$work/consumer_build/walk" "$prefix/share/mapless/simulator/maps/seed/reference.txt"
  # The installed Python module, where this build has it: imported from the prefix, a team stepped.
  if [ -f "$prefix/lib/python3/dist-packages/mapless/__init__.py" ]; then
    PYTHONPATH="$prefix/lib/python3/dist-packages" /usr/bin/python3 -c "
import mapless
env = mapless.ParallelEnv('$prefix/share/mapless/deploy/experiments/reference.pbtxt', robots=2, seed=1)
obs, infos = env.reset()
obs, rewards, *_ = env.step({a: 0 for a in env.agents})
assert mapless.__file__.startswith('$prefix'), mapless.__file__
print('package: the installed Python module stepped', len(rewards), 'robots')
"
  fi
  echo "package: an outside project found mapless in $prefix and ran the world library"
  ;;
*) echo "usage: package_test.sh build|contents|agent|consumer BIN SRC BUILD WORK" >&2; exit 2 ;;
esac
