#!/usr/bin/env bash
# Prints issue 7's targets beside what a benchmark run measured: the medians in CORE_JSON (Google
# Benchmark's --benchmark_out of mapless_core_bench) and the runs in DDS_JSON (`mapless bench dds
# --json`). A target whose benchmark is not in the files (filtered out, or not run) says so.
# Usage: deploy/bench-targets.sh [CORE_JSON] [DDS_JSON]   (default: build/bench/core.json, dds.json)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
core="${1:-$MAPLESS_BUILD/bench/core.json}"
dds="${2:-$MAPLESS_BUILD/bench/dds.json}"
for f in "$core" "$dds"; do
  [ -f "$f" ] || echo "bench-targets: $f does not exist (its rows say not measured)" >&2
done
awk -v core="$core" -v dds="$dds" '
  # Google Benchmark JSON: one field a line. Keeps each benchmark'"'"'s fields, by run name, from
  # its median when there are repetitions, else from its only run.
  function read_core(file,   line, name, median, skip, key, value) {
    while ((getline line < file) > 0) {
      if (line ~ /"name": "/) {
        name = line; sub(/.*"name": "/, "", name); sub(/".*/, "", name)
        skip = (name ~ /_(mean|stddev|cv)$/)
        median = (name ~ /_median$/)
        sub(/_(median|mean|stddev|cv)$/, "", name)
        continue
      }
      if (skip || name == "" || line !~ /^ *"[a-z_]+": [-0-9.e+]+,?$/) continue
      key = line; sub(/^ *"/, "", key); sub(/".*/, "", key)
      value = line; sub(/.*": /, "", value); sub(/,$/, "", value)
      if (median || !((name, key) in field)) field[name, key] = value + 0
    }
  }
  # Our DDS JSON: one run a line.
  function read_dds(file,   line, agents, profile, tps) {
    while ((getline line < file) > 0) {
      if (line !~ /"agents": /) continue
      agents = line; sub(/.*"agents": /, "", agents); sub(/,.*/, "", agents)
      profile = line; sub(/.*"profile": "/, "", profile); sub(/".*/, "", profile)
      if (line !~ /"ok": true/) { dds_run[agents, profile] = "failed"; continue }
      tps = line; sub(/.*"ticks_per_s": /, "", tps); sub(/,.*/, "", tps)
      dds_run[agents, profile] = tps + 0
    }
  }
  function row(what, measured, target, met) {
    printf "| %s | %s | %s | %s |\n", what, measured, target, met
  }
  function at_least(what, name, key, scale, unit, target) {
    if (!((name, key) in field)) { row(what, "not measured", ">= " target " " unit, ""); return }
    v = field[name, key] / scale
    row(what, sprintf("%.2f %s", v, unit), ">= " target " " unit, v >= target ? "yes" : "**no**")
  }
  BEGIN {
    read_core(core); read_dds(dds)
    print "| what | measured | target | met |"
    print "|---|---|---|---|"
    at_least("world step, 1 robot, 360 beams (reference map)", "BM_WorldStep/reference/1", "robot_steps_per_s", 1e6, "M robot-steps/s", 1.5)
    name = "BM_PolicyForward/208/1"
    if ((name, "real_time") in field) {
      us = field[name, "real_time"] / 1000  # ns
      row("policy forward, 208 inputs, batch 1", sprintf("%.2f us", us), "<= 2 us", us <= 2 ? "yes" : "**no**")
    } else row("policy forward, 208 inputs, batch 1", "not measured", "<= 2 us", "")
    at_least("in-process PPO training, end to end (4 envs)", "BM_TrainReference/envs:4/iterations:3", "env_steps_per_s", 1e3, "k env-steps/s", 100)
    split("2 5000 8 1500", t, " ")
    for (i = 1; i <= 3; i += 2) {
      what = "DDS lockstep, " t[i] " agents, shared memory"
      if (!((t[i], "shm") in dds_run)) row(what, "not measured", ">= " t[i + 1] " ticks/s", "")
      else if (dds_run[t[i], "shm"] == "failed") row(what, "failed (see the DDS table)", ">= " t[i + 1] " ticks/s", "**no**")
      else row(what, sprintf("%.0f ticks/s", dds_run[t[i], "shm"]), ">= " t[i + 1] " ticks/s", dds_run[t[i], "shm"] >= t[i + 1] ? "yes" : "**no**")
    }
  }'
