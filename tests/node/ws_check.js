// Watches a live `mapless launch --view` run with a Foxglove WebSocket client we did not write
// (@foxglove/ws-protocol on the `ws` package): subscribes to the Grid and SceneUpdate channels,
// decodes them with the schemas the server advertised, and checks every robot pose it received
// against the simulator's records of those ticks.
// Usage: node ws_check.js WS_URL RECORDS_DIR EPISODES
"use strict";
const fs = require("fs");
const path = require("path");
const WebSocket = require("ws");
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { readRecords, channelDecoder, metadata } = require("./lib");

function fail(message) {
  console.error(`ws check: FAILED: ${message}`);
  process.exit(1);
}

const [url, recordsDir, episodesArg] = process.argv.slice(2);
const wantEpisodes = Number(episodesArg || 2);
if (!url || !recordsDir) fail("usage: node ws_check.js WS_URL RECORDS_DIR EPISODES");

const frames = [];  // {episode, tick, poses: [[x, y]], cells}
let grids = 0, explored = 0, summaries = 0, serverName = "";
const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
const decoders = new Map();  // subscription id -> [topic, decode]
client.on("serverInfo", (info) => { serverName = info.name; });
client.on("error", (e) => fail(`client error: ${e && e.message ? e.message : e}`));
client.on("advertise", (channels) => {
  for (const ch of channels) {
    if (!["/map", "/explored", "/robots", "/episodes"].includes(ch.topic)) continue;
    const schema = { name: ch.schemaName, encoding: ch.schemaEncoding || ch.encoding, data: ch.schema };
    const decode = channelDecoder({ topic: ch.topic, messageEncoding: ch.encoding }, schema);
    decoders.set(client.subscribe(ch.id), [ch.topic, decode]);
  }
});
client.on("message", ({ subscriptionId, data }) => {
  const entry = decoders.get(subscriptionId);
  if (!entry) fail(`a message for subscription ${subscriptionId}, which was never made`);
  const [topic, decode] = entry;
  const msg = decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
  if (topic === "/map") {
    ++grids;
    if (msg.column_count <= 0 || msg.data.length % msg.column_count !== 0) fail("a map grid that does not fit its columns");
  } else if (topic === "/explored") {
    ++explored;
  } else if (topic === "/robots") {
    const robots = msg.entities.filter((e) => e.id.startsWith("robot_"));
    const m = metadata(robots[0]);
    frames.push({
      episode: Number(m.episode),
      tick: Number(m.tick),
      cells: robots.map((e) => [Number(metadata(e).cell_x), Number(metadata(e).cell_y)]),
      poses: robots.map((e) => [e.cylinders[0].pose.position.x, e.cylinders[0].pose.position.y]),
    });
  } else if (topic === "/episodes") {
    if (++summaries >= wantEpisodes) finish();
  }
});

let finishing = false;
async function finish() {
  if (finishing) return;
  finishing = true;
  client.close();
  // The simulator writes an episode's record when the episode ends: wait for the files.
  const episodes = [...new Set(frames.map((f) => f.episode))];
  const deadline = Date.now() + 30000;
  let records = readRecords(recordsDir);
  while (episodes.some((e) => !records.has(e)) && Date.now() < deadline) {
    await new Promise((r) => setTimeout(r, 200));
    records = readRecords(recordsDir);
  }
  if (frames.length < 10) fail(`only ${frames.length} scene updates received`);
  if (grids === 0 || explored === 0) fail(`no grid received (map ${grids}, explored ${explored})`);
  let checked = 0;
  for (const f of frames) {
    const rec = records.get(f.episode);
    if (!rec) fail(`episode ${f.episode}: no record in ${recordsDir}`);
    const want = f.tick === 0 ? rec.startCells : rec.steps[f.tick - 1];
    if (!want) fail(`episode ${f.episode} tick ${f.tick}: beyond the record's ${rec.steps.length} steps`);
    if (JSON.stringify(f.cells) !== JSON.stringify(want))
      fail(`episode ${f.episode} tick ${f.tick}: robots at ${JSON.stringify(f.cells)}, the simulator's record says ${JSON.stringify(want)}`);
    // The pose drawn is the team-frame position of that cell (no pose drift in this experiment).
    const start = rec.startCells[0];
    f.poses.forEach(([x, y], r) => {
      const ex = (want[r][0] - start[0]) * 0.2, ey = (want[r][1] - start[1]) * 0.2;
      if (Math.abs(x - ex) > 1e-9 || Math.abs(y - ey) > 1e-9) fail(`episode ${f.episode} tick ${f.tick}: robot ${r} drawn at (${x}, ${y}), its cell is at (${ex}, ${ey})`);
    });
    ++checked;
  }
  console.log(`ws check: ${serverName}: ${checked} scene updates over ${episodes.length} episodes match the simulator's records; ${grids} map and ${explored} explored grids; ${summaries} episode summaries`);
  process.exit(0);
}
setTimeout(() => fail(`timed out with ${frames.length} scene updates and ${summaries} summaries`), 90000);
