#!/usr/bin/env bash
# DDS Security: with --security, a distributed evaluation runs authenticated, access-controlled
# and encrypted, and
#  - a participant without security, and one whose certificate comes from another CA (posing as
#    the trainer), flood every topic with samples: none arrives (no process logs a dropped
#    sample) and the episodes are exactly the in-process ones;
#  - the same two cannot read the trajectories (they receive none), while a participant with a
#    valid robot identity can (the control that shows the spy works);
#  - a valid identity that may not publish a topic cannot create a writer on it: a robot cannot
#    publish policy updates or scans, nor another robot's trajectories (robots publish on topics of
#    their own), an extra identity cannot read trajectories, and a robot cannot read another
#    robot's scans.
set -euo pipefail
default_domain="34"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
cfg="$src/tests/data/parity_2robots_loss25.pbtxt"
"$src/deploy/security/make-certs.sh" "$work/certs" --robots 2 --extra observer > /dev/null
"$src/deploy/security/make-certs.sh" "$work/rogue" --robots 2 > /dev/null  # another CA, same names
d=(--domain "$domain" --config "$cfg")

# Refusals at build time, each naming what is wrong.
if "$bin/mapless_inject" "${d[@]}" --security "$work/certs" --name mapless-agent-0 --topics policy --seconds 1 > "$work/deny1.err" 2>&1; then
  echo "a robot identity created a policy writer"; exit 1
fi
grep -q "mapless/policy" "$work/deny1.err" || { echo "the refusal does not name the topic:"; cat "$work/deny1.err"; exit 1; }
# A robot cannot publish as another robot: robot 0's identity may not write robot 1's trajectories.
if "$bin/mapless_inject" "${d[@]}" --security "$work/certs" --name mapless-agent-0 --as-robot 1 --topics trajectory --seconds 1 > "$work/deny4.err" 2>&1; then
  echo "robot 0's identity created a writer on robot 1's trajectory topic"; exit 1
fi
grep -q "mapless/trajectory/1" "$work/deny4.err" || { echo "the refusal does not name the topic:"; cat "$work/deny4.err"; exit 1; }
if "$bin/mapless_inject" "${d[@]}" --security "$work/certs" --name mapless-agent-1 --topics scan --seconds 1 > "$work/deny2.err" 2>&1; then
  echo "a robot identity created a scan writer"; exit 1
fi
if "$bin/mapless_inject" "${d[@]}" --security "$work/certs" --name observer --spy --seconds 1 > "$work/deny3.err" 2>&1; then
  echo "an identity without the right read trajectories"; exit 1
fi
grep -q "mapless/trajectory" "$work/deny3.err" || { echo "the refusal does not name the topic:"; cat "$work/deny3.err"; exit 1; }
# An agent's identity reads only its own robot's scans: robot 1's may not read robot 0's (the
# control: robot 0's may).
if "$bin/mapless_inject" "${d[@]}" --security "$work/certs" --name mapless-agent-1 --spy --topics scan --as-robot 0 --seconds 1 > "$work/deny5.err" 2>&1; then
  echo "robot 1's identity read robot 0's scans"; exit 1
fi
grep -q "mapless/scan/0" "$work/deny5.err" || { echo "the refusal does not name the topic:"; cat "$work/deny5.err"; exit 1; }
"$bin/mapless_inject" "${d[@]}" --security "$work/certs" --name mapless-agent-0 --spy --topics scan --as-robot 0 --seconds 1 > "$work/allow5.txt" 2>&1 || {
  echo "robot 0's identity could not read its own scans:"; cat "$work/allow5.txt"; exit 1; }
if "$bin/mapless-agent" "${d[@]}" --robot-id 0 --security "$work/nowhere" > "$work/nodir.err" 2>&1; then echo "a missing security folder was accepted"; exit 1; fi
grep -q "nowhere" "$work/nodir.err" || { echo "the error does not name the folder:"; cat "$work/nodir.err"; exit 1; }

# The experiment file's security_dir turns security on too (relative to the file): a missing folder
# named there is refused by name, a valid one runs an episode.
mkdir -p "$work/exp"
sed -e "s|\"\.\./\.\./|\"$src/|g" "$cfg" > "$work/exp/secure.pbtxt"
echo 'security_dir: "../certs"' >> "$work/exp/secure.pbtxt"
sed -e 's|security_dir: "../certs"|security_dir: "../no_certs_here"|' "$work/exp/secure.pbtxt" > "$work/exp/insecure.pbtxt"
if "$bin/mapless-agent" --config "$work/exp/insecure.pbtxt" --domain "$domain" --robot-id 0 > "$work/nocerts.err" 2>&1; then
  echo "an experiment naming a missing security folder was accepted"; exit 1
fi
grep -q "no_certs_here" "$work/nocerts.err" || { echo "the error does not name the folder:"; cat "$work/nocerts.err"; exit 1; }
"$bin/mapless" launch --config "$work/exp/secure.pbtxt" --domain "$domain" --episodes 1 --out "$work/by_config" > /dev/null 2>&1 || {
  echo "a run secured by the experiment file failed"; tail -n 5 "$work/by_config/"*.log; exit 1; }

# 100 episodes: long enough (a few seconds) for the spies' secure handshakes to finish while the
# run goes on; 3 episodes ended before the control spy was matched once the lockstep got faster.
"$bin/mapless" eval --config "$cfg" --episodes 100 --records "$work/eval" > /dev/null
# Intruders and spies, started before the run and alive through it.
"$bin/mapless_inject" "${d[@]}" --seconds 120 2> /dev/null & pids+=($!)
"$bin/mapless_inject" "${d[@]}" --security "$work/rogue" --name mapless-trainer --topics policy --seconds 120 2> /dev/null & pids+=($!)
"$bin/mapless_inject" "${d[@]}" --security "$work/rogue" --name mapless-agent-0 --as-robot 0 --topics trajectory,action,rollout --seconds 120 2> /dev/null & pids+=($!)
"$bin/mapless_inject" "${d[@]}" --spy --seconds 25 > "$work/spy_plain.txt" 2> /dev/null & spy1=$!; pids+=($spy1)
"$bin/mapless_inject" "${d[@]}" --security "$work/rogue" --name mapless-agent-0 --spy --seconds 25 > "$work/spy_rogue.txt" 2> /dev/null & spy2=$!; pids+=($spy2)
"$bin/mapless_inject" "${d[@]}" --security "$work/certs" --name mapless-agent-1 --spy --seconds 25 > "$work/spy_valid.txt" 2> /dev/null & spy3=$!; pids+=($spy3)
sleep 1
"$bin/mapless" launch "${d[@]}" --security "$work/certs" --episodes 100 --out "$work/launch" > "$work/launch.txt" 2> "$work/launch.err" || {
  echo "the secure run failed:"; cat "$work/launch.err"; tail -n 20 "$work/launch/"*.log; exit 1; }
diff -r "$work/eval" "$work/launch/records" > "$work/diff.txt" || { echo "the secure run differs from the in-process one:"; head -n 20 "$work/diff.txt"; exit 1; }
if grep -h "dropped a bad" "$work/launch/"*.log; then echo "an intruder's samples reached a process"; exit 1; fi
wait "$spy1" "$spy2" "$spy3"
plain=$(sed -nE 's/.*received ([0-9]+) trajectories/\1/p' "$work/spy_plain.txt")
rogue=$(sed -nE 's/.*received ([0-9]+) trajectories/\1/p' "$work/spy_rogue.txt")
valid=$(sed -nE 's/.*received ([0-9]+) trajectories/\1/p' "$work/spy_valid.txt")
[ "$plain" = 0 ] && [ "$rogue" = 0 ] || { echo "spies read trajectories: unauthenticated $plain, other CA $rogue"; exit 1; }
[ "${valid:-0}" -gt 0 ] || { echo "the control spy with a valid identity read nothing: the test proves nothing"; exit 1; }
echo "security: intruders without a valid certificate read 0 trajectories (a valid identity read $valid) and injected nothing; permissions refused 4 writers/readers; the secure run matched the in-process episodes"
