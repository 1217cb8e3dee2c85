// Compares what a Cyclone DDS peer read of a mapless run (tests/interop/cyclone_peer.c, one JSON
// line per sample) with the same episodes recorded in one process (`mapless eval --mcap`, whose
// episodes are the run's, step for step) and with the simulator's episode records: scans (every
// range, and the team state each carries for a centralised critic, computed here again from the
// records' cells and rates), poses, moves, trajectories and episode summaries, field by field.
// Usage: node cyclone_check.js WATCH.jsonl EVAL.mcap RECORDS_DIR EXPERIMENT.pbtxt
"use strict";
const fs = require("fs");
const { McapIndexedReader } = require("@mcap/core");
const { readRecords, channelDecoder, metadata } = require("./lib");

function fail(message) {
  console.error(`cyclone check: FAILED: ${message}`);
  process.exit(1);
}

async function frames(file) {
  const bytes = fs.readFileSync(file);
  const reader = await McapIndexedReader.Initialize({
    readable: { size: async () => BigInt(bytes.length), read: async (o, l) => bytes.subarray(Number(o), Number(o + l)) },
  });
  const decode = new Map(), topic = new Map();
  for (const [id, ch] of reader.channelsById) {
    decode.set(id, channelDecoder(ch, reader.schemasById.get(ch.schemaId)));
    topic.set(id, ch.topic);
  }
  // Messages of one frame share a log time; /robots names its episode and tick.
  const byTime = new Map();
  for await (const m of reader.readMessages()) {
    const t = m.logTime.toString();
    if (!byTime.has(t)) byTime.set(t, {});
    byTime.get(t)[topic.get(m.channelId)] = decode.get(m.channelId)(m.data);
  }
  const out = new Map();
  for (const f of byTime.values()) {
    if (!f["/robots"]) continue;
    const robots = f["/robots"].entities.filter((e) => e.id.startsWith("robot_"));
    const m = metadata(robots[0]);
    const key = `${m.episode}/${m.tick}`;
    out.set(key, {
      poses: robots.map((e) => {
        const p = e.cylinders[0].pose;
        return { x: p.position.x, y: p.position.y, theta: 2 * Math.atan2(p.orientation.z, p.orientation.w) };
      }),
      scans: robots.map((_, r) => (f[`/robot_${r}/scan`] ? f[`/robot_${r}/scan`].ranges : null)),
      trajectories: robots.map((_, r) => {
        const e = f["/robots"].entities.find((x) => x.id === `trajectory_${r}`);
        return e ? e.spheres.map((s) => [s.pose.position.x, s.pose.position.y]) : [];
      }),
    });
  }
  return out;
}

// The team state of a scan (team_state_features in simulator/src/world.cpp): the team's exploration
// rate, the share of max_episode_steps used, the team size / 16, and the distances to the nearest
// teammate and to the teammates on average in units of 10 m, from the record's cells after the
// scan's tick (the start cells at tick 0, where the record has no rate to compare).
function checkTeamState(s, rec, maxSteps) {
  const where = `scan robot ${s.robot} episode ${s.episode} tick ${s.tick}`;
  if (!rec) fail(`${where}: no record`);
  if (!Array.isArray(s.team_state) || s.team_state.length !== 5) fail(`${where}: no team state of 5 numbers`);
  const cells = s.tick === 0 ? rec.startCells : rec.steps[s.tick - 1];
  if (!cells || !cells[s.robot]) fail(`${where}: the record has no cells at this tick`);
  const [x, y] = cells[s.robot];
  const d = cells.filter((_, j) => j !== s.robot).map(([cx, cy]) => (Math.hypot(cx - x, cy - y) * 0.2) / 10);
  const want = [
    s.tick === 0 ? s.team_state[0] : rec.rates[s.tick - 1],
    s.tick / maxSteps,
    cells.length / 16,
    d.length ? Math.min(...d) : 0,
    d.length ? d.reduce((a, b) => a + b, 0) / d.length : 0,
  ];
  want.forEach((w, i) => {
    if (w === null || w === undefined || Math.abs(Math.fround(w) - s.team_state[i]) > 1e-6 * Math.max(1, Math.abs(w)))
      fail(`${where}: team_state[${i}] ${s.team_state[i]}, from the record ${w}`);
  });
}

const near = (a, b) => Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(a), Math.abs(b));
// Angles compared on the circle (the quaternion gives them back within (-pi, pi]).
const sameAngle = (a, b) => Math.abs(Math.atan2(Math.sin(a - b), Math.cos(a - b))) <= 1e-9;

async function main() {
  const [watchFile, mcapFile, recordsDir, experimentFile] = process.argv.slice(2);
  if (!watchFile || !mcapFile || !recordsDir || !experimentFile)
    fail("usage: node cyclone_check.js WATCH.jsonl EVAL.mcap RECORDS_DIR EXPERIMENT.pbtxt");
  const maxSteps = Number((/max_episode_steps: (\d+)/.exec(fs.readFileSync(experimentFile, "utf8")) || [])[1]);
  if (!(maxSteps > 0)) fail(`${experimentFile}: no max_episode_steps`);
  const lines = fs.readFileSync(watchFile, "utf8").split("\n").filter(Boolean).map((l) => JSON.parse(l));
  const eval_ = await frames(mcapFile);
  const records = readRecords(recordsDir);
  const counts = {};
  const frameOf = (s) => {
    const f = eval_.get(`${s.episode}/${s.tick}`);
    if (!f) fail(`${s.topic} of episode ${s.episode} tick ${s.tick}: no such tick in the in-process episodes`);
    return f;
  };
  for (const s of lines) {
    counts[s.topic] = (counts[s.topic] || 0) + 1;
    if (s.topic === "scan" || s.topic === "pose") {
      if (s.env !== 0) fail(`${s.topic}: env ${s.env}`);
      const f = frameOf(s);
      const want = f.poses[s.robot];
      if (!near(s.x, want.x) || !near(s.y, want.y) || !sameAngle(s.theta, want.theta))
        fail(`${s.topic} robot ${s.robot} episode ${s.episode} tick ${s.tick}: pose (${s.x}, ${s.y}, ${s.theta}), in process (${want.x}, ${want.y}, ${want.theta})`);
      if (s.topic === "scan") {
        const ranges = f.scans[s.robot];
        if (!ranges || ranges.length !== 360 || s.ranges.length !== 360) fail(`scan robot ${s.robot}: not 360 ranges`);
        for (let b = 0; b < 360; ++b)
          if (Math.fround(s.ranges[b]) !== Math.fround(ranges[b]))
            fail(`scan robot ${s.robot} episode ${s.episode} tick ${s.tick} beam ${b}: ${s.ranges[b]} m, in process ${ranges[b]} m`);
        checkTeamState(s, records.get(s.episode), maxSteps);
      }
    } else if (s.topic === "action") {
      const rec = records.get(s.episode);
      if (!rec) fail(`action of episode ${s.episode}: no record`);
      const step = rec.actions[s.tick];
      if (!step || step[s.robot] !== s.move) fail(`action robot ${s.robot} episode ${s.episode} tick ${s.tick}: move ${s.move}, the record has ${step && step[s.robot]}`);
    } else if (s.topic === "trajectory") {
      const want = frameOf(s).trajectories[s.robot];
      for (let i = 0; i < s.values.length / 2; ++i) {
        const [x, y] = i < want.length ? want[i] : [0, 0];
        if (Math.fround(s.values[2 * i]) !== Math.fround(x) || Math.fround(s.values[2 * i + 1]) !== Math.fround(y))
          fail(`trajectory robot ${s.robot} episode ${s.episode} tick ${s.tick} point ${i}: (${s.values[2 * i]}, ${s.values[2 * i + 1]}), in process (${x}, ${y})`);
      }
    } else if (s.topic === "episode_summary") {
      const rec = records.get(s.episode);
      if (!rec) fail(`summary of episode ${s.episode}: no record`);
      if (s.steps !== rec.steps.length) fail(`summary of episode ${s.episode}: ${s.steps} steps, the record has ${rec.steps.length}`);
      if (Math.fround(s.exploration_rate) !== Math.fround(rec.finalRate))
        fail(`summary of episode ${s.episode}: rate ${s.exploration_rate}, the record has ${rec.finalRate}`);
      s.path_length_m.forEach((p, r) => {
        if (Math.fround(p) !== Math.fround(rec.pathLengths[r])) fail(`summary of episode ${s.episode} robot ${r}: path ${p} m, the record has ${rec.pathLengths[r]} m`);
      });
    }
  }
  for (const t of ["scan", "pose", "action", "trajectory", "episode_summary", "links"])
    if (!counts[t]) fail(`no ${t} sample was read`);
  const ticks = [...records.values()].reduce((n, r) => n + r.steps.length, 0);
  if (counts.episode_summary !== records.size) fail(`${counts.episode_summary} summaries for ${records.size} records`);
  if (counts.action !== 2 * ticks) fail(`${counts.action} moves read, the records have ${2 * ticks}`);
  console.log(`cyclone check: ${Object.entries(counts).map(([t, n]) => `${n} ${t}`).join(", ")} read by Cyclone DDS, ` +
              `equal field by field to the in-process episodes and the simulator's records`);
}
main().catch((e) => fail(e.stack || String(e)));
