// Checks the memories of what was seen that a Cyclone DDS peer read in the trajectory samples of a
// run of the hand-made explorer (tests/interop/cyclone_peer.c watch, one JSON line per sample),
// against the scans it read in the same run: every trajectory carries a memory within the
// experiment's bounds, and at an episode's first tick each robot's memory holds one viewpoint,
// where the robot stands, whose ranges are its scan's, each sector's nearest return within the
// exploration radius in 255 steps (docs/interoperability.md).
// Usage: node cyclone_seen_check.js WATCH.jsonl SECTORS VIEWPOINTS OPENINGS RADIUS_M
"use strict";
const fs = require("fs");

function fail(message) {
  console.error(`cyclone seen check: FAILED: ${message}`);
  process.exit(1);
}

const [file, sectorsArg, viewpointsArg, openingsArg, radiusArg] = process.argv.slice(2);
const S = Number(sectorsArg), B = Number(viewpointsArg), M = Number(openingsArg), R = Number(radiusArg);
if (!file || !(S > 0 && B > 0 && M >= 0 && R > 0)) fail("usage: cyclone_seen_check.js WATCH.jsonl SECTORS VIEWPOINTS OPENINGS RADIUS_M");
const lines = fs.readFileSync(file, "utf8").split("\n").filter((l) => l.length > 0).map((l) => JSON.parse(l));
const scans = new Map();
for (const s of lines) if (s.topic === "scan") scans.set(`${s.robot}/${s.episode}/${s.tick}`, s);

// What the memory keeps of a scan: each sector's nearest return (sector k centred on beam k * 360 / S).
function compress(ranges) {
  const per = 360 / S, out = [];
  for (let k = 0; k < S; ++k) {
    let r = R;
    for (let j = 0; j < per; ++j) {
      const b = ranges[(((k * per - Math.floor(per / 2) + j) % 360) + 360) % 360];
      if (Number.isFinite(b) && b < r) r = b;
    }
    out.push(Math.round((r / R) * 255));
  }
  return out;
}

let trajectories = 0, starts = 0, most = 0, withOpenings = 0;
for (const t of lines) {
  if (t.topic !== "trajectory") continue;
  ++trajectories;
  const where = `robot ${t.robot} episode ${t.episode} tick ${t.tick}`;
  const m = t.seen;
  if (!m) fail(`${where}: the trajectory carries no memory`);
  if (m.sectors !== S) fail(`${where}: ${m.sectors} sectors, the experiment's are ${S}`);
  if (m.xy.length % 2 !== 0) fail(`${where}: an odd number of coordinates`);
  const n = m.xy.length / 2;
  if (n > B) fail(`${where}: ${n} viewpoints, a message sends at most ${B}`);
  if (m.ranges.length !== n * S) fail(`${where}: ${m.ranges.length} ranges for ${n} viewpoints of ${S} sectors`);
  if (m.ranges.some((r) => r < 0 || r > 255)) fail(`${where}: a range outside 0-255`);
  if (m.opening_xy.length % 4 !== 0) fail(`${where}: ${m.opening_xy.length} opening coordinates, not 4 an opening`);
  const openings = m.opening_xy.length / 4;
  if (openings > M) fail(`${where}: ${openings} openings, the memory holds ${M}`);
  most = Math.max(most, n);
  if (openings > 0) ++withOpenings;
  if (t.tick !== 0) continue;
  const scan = scans.get(`${t.robot}/${t.episode}/0`);
  if (!scan) fail(`${where}: no scan of that tick was read`);
  if (n !== 1) fail(`${where}: ${n} viewpoints at the first tick, not 1`);
  const x = Math.round(scan.x / 0.025), y = Math.round(scan.y / 0.025);
  if (m.xy[0] !== x || m.xy[1] !== y) fail(`${where}: the viewpoint at (${m.xy}) steps, the robot at (${x}, ${y})`);
  const want = compress(scan.ranges);
  for (let k = 0; k < S; ++k)
    if (Math.abs(m.ranges[k] - want[k]) > 1) fail(`${where}: sector ${k} reads ${m.ranges[k]}, its scan ${want[k]}`);
  ++starts;
}
if (trajectories === 0) fail("no trajectory sample was read");
if (starts === 0) fail("no first tick of an episode was read");
if (most < 2) fail("no memory held more than one viewpoint");
if (withOpenings === 0) fail("no memory held an opening");
console.log(`cyclone seen check: ${trajectories} memories read by Cyclone DDS within their bounds (up to ${most} viewpoints), ` +
            `the ${starts} of first ticks equal to their robots' poses and scans`);
