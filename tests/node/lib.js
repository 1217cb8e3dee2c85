// Helpers of the Node.js tests: reading mapless's episode records and decoding Foxglove channels
// with protobufjs from the FileDescriptorSet a channel carries (as Foxglove does).
"use strict";
const fs = require("fs");
const path = require("path");
const protobuf = require("protobufjs");
require("protobufjs/ext/descriptor");

// The cells of one record (record::Episode, Protobuf text format): start cells, then each step's.
function readRecord(file) {
  const text = fs.readFileSync(file, "utf8");
  const starts = [...text.matchAll(/^start_cell_xy: (-?\d+)$/gm)].map((m) => Number(m[1]));
  const startCells = [];
  for (let i = 0; i + 1 < starts.length; i += 2) startCells.push([starts[i], starts[i + 1]]);
  const blocks = text.split(/^step \{$/m).slice(1);
  const steps = blocks.map((block) =>
    [...block.matchAll(/robot \{[^}]*?cell_x: (-?\d+)\s+cell_y: (-?\d+)/g)].map((m) => [Number(m[1]), Number(m[2])]));
  const actions = blocks.map((block) => [...block.matchAll(/robot \{\s*action: (\d+)/g)].map((m) => Number(m[1])));
  // The team's exploration rate after each step (the step's own line, after its robots).
  const rates = blocks.map((block) => {
    const m = /^\s*team_exploration_rate: ([0-9.e+-]+)$/m.exec(block);
    return m ? Number(m[1]) : null;
  });
  const final = /^final_exploration_rate: ([0-9.e+-]+)$/m.exec(text);
  const pathLengths = [...text.matchAll(/^path_length_m: ([0-9.e+-]+)$/gm)].map((m) => Number(m[1]));
  return { startCells, steps, actions, rates, finalRate: final ? Number(final[1]) : null, pathLengths };
}

// Every episode_<e>.pbtxt of a folder, by episode number.
function readRecords(dir) {
  const out = new Map();
  for (const name of fs.readdirSync(dir)) {
    const m = /^episode_(\d+)\.pbtxt$/.exec(name);
    if (m) out.set(Number(m[1]), readRecord(path.join(dir, name)));
  }
  return out;
}

// A decoder per channel: protobuf from the schema's FileDescriptorSet, JSON by JSON.parse.
function channelDecoder(channel, schema) {
  if (channel.messageEncoding === "json") {
    const td = new TextDecoder();
    return (data) => JSON.parse(td.decode(data));
  }
  if (channel.messageEncoding !== "protobuf") throw new Error(`channel ${channel.topic}: encoding ${channel.messageEncoding}`);
  if (!schema || schema.encoding !== "protobuf") throw new Error(`channel ${channel.topic}: no protobuf schema`);
  const set = protobuf.Root.fromDescriptor(protobuf.util.isString(schema.data) ? Buffer.from(schema.data, "base64") : schema.data);
  const type = set.lookupType(schema.name);
  return (data) => type.toObject(type.decode(data), { longs: Number, defaults: true });
}

function metadata(entity) {
  const m = {};
  for (const kv of entity.metadata || []) m[kv.key] = kv.value;
  return m;
}

module.exports = { readRecords, channelDecoder, metadata };
