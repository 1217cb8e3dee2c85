// Reads an MCAP file of `mapless eval --mcap` with @mcap/core's indexed reader, decodes every
// message of every channel with its schema, and checks it against the run's episode records
// and (with LOGS_DIR, a `mapless launch` folder) the last link figures against the agents' logs:
// usage: node mcap_check.js FILE.mcap RECORDS_DIR [LOGS_DIR]. Then checks that a truncated copy is refused.
"use strict";
const fs = require("fs");
const os = require("os");
const path = require("path");
const { McapIndexedReader } = require("@mcap/core");
const { readRecords, channelDecoder, metadata } = require("./lib");

function fileReadable(file) {
  const fd = fs.openSync(file, "r");
  const size = fs.fstatSync(fd).size;
  return {
    size: async () => BigInt(size),
    read: async (offset, length) => {
      const buf = Buffer.alloc(Number(length));
      fs.readSync(fd, buf, 0, Number(length), Number(offset));
      return new Uint8Array(buf.buffer, buf.byteOffset, buf.byteLength);
    },
  };
}

function fail(message) {
  console.error(`mcap check: FAILED: ${message}`);
  process.exit(1);
}

async function main() {
  const [file, recordsDir, logsDir] = process.argv.slice(2);
  if (!file || !recordsDir) fail("usage: node mcap_check.js FILE.mcap RECORDS_DIR");
  const records = readRecords(recordsDir);
  if (records.size === 0) fail(`no episode records in ${recordsDir}`);
  const reader = await McapIndexedReader.Initialize({ readable: fileReadable(file) });
  if (reader.chunkIndexes.length === 0) fail("no chunk index: the file is not indexed");
  if (!reader.statistics) fail("no statistics record");
  const decoders = new Map();
  const byTopic = new Map();
  for (const [id, channel] of reader.channelsById) {
    decoders.set(id, channelDecoder(channel, reader.schemasById.get(channel.schemaId)));
    byTopic.set(id, channel.topic);
  }
  const counts = new Map();
  const robotsByEpisode = new Map();  // episode -> [ {tick, cells} ]
  const episodes = [];
  let lastLinks = null;
  let previousTime = -1n;
  for await (const msg of reader.readMessages()) {
    const topic = byTopic.get(msg.channelId);
    const decoded = decoders.get(msg.channelId)(msg.data);  // throws on a message its schema does not fit
    if (msg.logTime < previousTime) fail(`${topic}: log times go backwards`);
    previousTime = msg.logTime;
    counts.set(topic, (counts.get(topic) || 0) + 1);
    if (topic === "/robots") {
      const robots = decoded.entities.filter((e) => e.id.startsWith("robot_"));
      if (robots.length === 0) fail("a SceneUpdate without robots");
      const m = metadata(robots[0]);
      const cells = robots.map((e) => [Number(metadata(e).cell_x), Number(metadata(e).cell_y)]);
      const ep = Number(m.episode);
      if (!robotsByEpisode.has(ep)) robotsByEpisode.set(ep, []);
      robotsByEpisode.get(ep).push({ tick: Number(m.tick), cells });
    } else if (topic === "/episodes") {
      episodes.push(decoded);
    } else if (topic === "/links") {
      lastLinks = decoded;
    } else if (topic === "/map" || topic === "/explored") {
      if (decoded.cell_stride !== 1 || decoded.row_stride !== decoded.column_count || decoded.data.length % decoded.row_stride !== 0)
        fail(`${topic}: a grid of ${decoded.data.length} bytes does not fit ${decoded.column_count} columns`);
    } else if (topic.endsWith("/scan")) {
      if (decoded.ranges.length !== 360) fail(`${topic}: ${decoded.ranges.length} ranges, not 360`);
    }
  }
  // The statistics record agrees with what was read.
  for (const [id, n] of reader.statistics.channelMessageCounts) {
    const topic = byTopic.get(id);
    if (BigInt(counts.get(topic) || 0) !== n) fail(`${topic}: statistics say ${n} messages, ${counts.get(topic) || 0} read`);
  }
  if (episodes.length !== records.size) fail(`${episodes.length} episode summaries, ${records.size} records`);
  let ticks = 0;
  for (const [e, rec] of records) {
    const seen = robotsByEpisode.get(e) || [];
    if (seen.length !== rec.steps.length + 1) fail(`episode ${e}: ${seen.length} scene updates, record has ${rec.steps.length} steps`);
    for (const { tick, cells } of seen) {
      const want = tick === 0 ? rec.startCells : rec.steps[tick - 1];
      if (JSON.stringify(cells) !== JSON.stringify(want))
        fail(`episode ${e} tick ${tick}: robots at ${JSON.stringify(cells)}, the record says ${JSON.stringify(want)}`);
      ++ticks;
    }
    const summary = episodes.find((s) => s.episode === e);
    if (!summary || summary.steps !== rec.steps.length) fail(`episode ${e}: summary steps differ from the record`);
  }
  if ((counts.get("/explored") || 0) !== ticks) fail("one explored grid per tick expected");
  let linksChecked = 0;
  if (logsDir) {
    // "mapless-agent 1: link 0->1: 131 sent, 131 arrived over DDS (...), loss model let 93 of 131 through (...)"
    for (const name of fs.readdirSync(logsDir).filter((n) => /^agent\d+\.log$/.test(n))) {
      const text = fs.readFileSync(path.join(logsDir, name), "utf8");
      for (const m of text.matchAll(/link (\d+)->(\d+): (\d+) sent, (\d+) arrived over DDS .*loss model let (\d+) of (\d+) through/g)) {
        const [from, to, sent, arrived, let_through, decided] = m.slice(1).map(Number);
        const got = lastLinks && lastLinks.links.find((l) => l.from === from && l.to === to);
        if (!got) fail(`link ${from}->${to}: not in the last /links message`);
        const want = { sent, arrived, decided, let_through };
        for (const k of Object.keys(want))
          if (got[k] !== want[k]) fail(`link ${from}->${to}: ${k} ${got[k]} in the recording, ${want[k]} in ${name}`);
        ++linksChecked;
      }
    }
    if (linksChecked === 0) fail(`no link lines in the agents' logs of ${logsDir}`);
  }
  // A truncated copy must be refused, not read as valid.
  const cut = path.join(os.tmpdir(), `mapless_truncated_${process.pid}.mcap`);
  const bytes = fs.readFileSync(file);
  fs.writeFileSync(cut, bytes.subarray(0, Math.floor(bytes.length * 0.6)));
  let refused = null;
  try {
    await McapIndexedReader.Initialize({ readable: fileReadable(cut) });
  } catch (e) {
    refused = e.message;
  }
  fs.unlinkSync(cut);
  if (refused === null) fail("a truncated copy was opened as a valid file");
  const summary = [...counts].map(([t, n]) => `${t} ${n}`).join(", ");
  console.log(`mcap check: ${reader.chunkIndexes.length} chunks, ${records.size} episodes, ${ticks} ticks match the records; ${summary}`);
  if (logsDir) console.log(`mcap check: ${linksChecked} links' figures match the agents' logs`);
  console.log(`mcap check: truncated copy refused (${refused})`);
}

main().catch((e) => fail(e.stack || String(e)));
