// Clients that break the Foxglove WebSocket protocol, against a live mapless-view: each must be
// dropped (closed with the right code) while a well-behaved client keeps receiving.
// Usage: node ws_bad_clients.js WS_URL
"use strict";
const http = require("http");
const WebSocket = require("ws");
const { FoxgloveClient } = require("@foxglove/ws-protocol");

const url = process.argv[2];
const subprotocol = FoxgloveClient.SUPPORTED_SUBPROTOCOL;
function fail(message) {
  console.error(`bad clients: FAILED: ${message}`);
  process.exit(1);
}
if (!url) fail("usage: node ws_bad_clients.js WS_URL");

let received = 0;
const good = new FoxgloveClient({ ws: new WebSocket(url, [subprotocol]) });
good.on("advertise", (channels) => {
  const robots = channels.find((c) => c.topic === "/robots");
  if (!robots) fail("no /robots channel advertised");
  good.subscribe(robots.id);
});
good.on("message", () => { ++received; });
good.on("close", () => fail("the well-behaved client was closed"));

// Opens a client, does `act` once it is advertised to, and resolves with the close code.
function misbehave(name, act, protocols = [subprotocol]) {
  return new Promise((resolve) => {
    const ws = new WebSocket(url, protocols);
    let advertised = false;
    ws.on("message", (data, isBinary) => {
      if (isBinary || advertised) return;
      if (JSON.parse(data.toString()).op === "advertise") {
        advertised = true;
        act(ws);
      }
    });
    ws.on("close", (code) => resolve({ name, code }));
    ws.on("unexpected-response", (req, res) => resolve({ name, code: `HTTP ${res.statusCode}` }));
    ws.on("error", () => {});
    setTimeout(() => resolve({ name, code: "still open" }), 10000);
  });
}

function status() {
  return new Promise((resolve, reject) => {
    http.get(url.replace("ws://", "http://") + "/status", (res) => {
      let body = "";
      res.on("data", (c) => (body += c));
      res.on("end", () => resolve(JSON.parse(body)));
    }).on("error", reject);
  });
}

async function main() {
  const until = Date.now() + 30000;
  while (received < 3 && Date.now() < until) await new Promise((r) => setTimeout(r, 50));
  if (received < 3) fail(`the well-behaved client received ${received} messages`);
  const cases = [
    ["garbage text", (ws) => ws.send("this is not JSON {"), 1007],
    ["JSON without an op", (ws) => ws.send(JSON.stringify({ hello: 1 })), 1007],
    ["binary frame", (ws) => ws.send(Buffer.from([1, 2, 3, 4])), 1003],
    ["oversized frame", (ws) => ws.send("x".repeat(200 * 1024)), 1009],
    ["unknown op", (ws) => ws.send(JSON.stringify({ op: "launchMissiles" })), 1002],
    ["subscribe to a channel never advertised", (ws) => ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: 9999 }] })), 1002],
    ["unsubscribe before subscribing", (ws) => ws.send(JSON.stringify({ op: "unsubscribe", subscriptionIds: [5] })), 1002],
    ["the same subscription id twice", (ws) => {
      ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 7, channelId: 0 }] }));
      ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 7, channelId: 1 }] }));
    }, 1002],
  ];
  const results = [];
  for (const [name, act, code] of cases) {
    const r = await misbehave(name, act);
    if (r.code !== code) fail(`${name}: closed with ${r.code}, expected ${code}`);
    results.push(`${name} -> ${r.code}`);
  }
  const wrong = await misbehave("wrong subprotocol", () => {}, ["not.foxglove"]);
  if (wrong.code !== "HTTP 400") fail(`a client of another subprotocol: ${wrong.code}, expected the handshake refused (HTTP 400)`);
  results.push(`wrong subprotocol -> ${wrong.code}`);
  // A client that subscribes to everything and then stops reading: its queue fills, its oldest
  // messages are dropped and counted, and nobody else waits for it.
  const stalled = new WebSocket(url, [subprotocol]);
  await new Promise((resolve) => {
    stalled.on("message", (data, isBinary) => {
      if (isBinary) return;
      const msg = JSON.parse(data.toString());
      if (msg.op !== "advertise") return;
      stalled.send(JSON.stringify({ op: "subscribe", subscriptions: msg.channels.map((c) => ({ id: c.id + 1, channelId: c.id })) }));
      stalled._socket.pause();
      resolve();
    });
  });
  let dropped = 0;
  const until3 = Date.now() + 30000;
  while (dropped === 0 && Date.now() < until3) {
    await new Promise((r) => setTimeout(r, 200));
    dropped = (await status()).messages_dropped;
  }
  if (dropped === 0) fail("a stalled client's queue never overflowed (nothing dropped in 30 s)");
  results.push(`stalled client: ${dropped} oldest messages dropped`);
  const before = received;
  const until2 = Date.now() + 20000;
  while (received <= before + 2 && Date.now() < until2) await new Promise((r) => setTimeout(r, 50));
  if (received <= before + 2) fail("the well-behaved client stopped receiving after the bad ones");
  const s = await status();
  if (s.clients_dropped < cases.length) fail(`/status counts ${s.clients_dropped} dropped clients, expected ${cases.length}`);
  good.close();
  stalled.terminate();
  console.log(`bad clients: ${cases.length} dropped (${results.join("; ")}); the good client kept receiving (${received} messages); /status: ${s.clients_dropped} dropped`);
  process.exit(0);
}
main().catch((e) => fail(e.stack || String(e)));
