// A Foxglove WebSocket viewer for the live-view tests (tests/python/test_live_view.py),
// on Foxglove's own client library (npm @foxglove/ws-protocol) and protobufjs,
// which decodes the SDK's protobuf messages with the schema the server advertises.
//
// node live_client.cjs URL MODE SECONDS [TOPIC...]
//   MODE read:  subscribe to TOPICs (every advertised one if none), print each
//               message as a JSON line {topic, log_time, message}, until the server
//               closes the connection or SECONDS pass.
//   MODE advertise: print {"advertised": [{topic, encoding, schemaName}, ...]} once the
//               server has advertised its channels, and disconnect.
//   MODE stall: subscribe, then stop reading the socket after the first message
//               (the server's queue for this viewer fills), after SECONDS read
//               again for a second, then disconnect abruptly. Prints {"stalled": N,
//               "gap": G}: N messages read, G the largest step in seconds between
//               the log times of two successive /quadsim/state messages read (the
//               messages the server dropped while the viewer did not read).
// NODE_PATH must name the node_modules folder that holds the packages.
"use strict";
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");
const protobuf = require("protobufjs");
const descriptor = require("protobufjs/ext/descriptor");

const [url, mode, seconds, ...wanted] = process.argv.slice(2);
// NOTE: the SDK's server (foxglove 0.30) speaks the ws-protocol spec under the
// subprotocol name `foxglove.sdk.v1` (channel advertisements with inline schemas,
// what ws-protocol 0.8's `foxglove.websocket.v1` is); FoxgloveClient takes any
// socket that negotiated a compatible subprotocol.
const ws = new WebSocket(url, ["foxglove.sdk.v1"]);
const client = new FoxgloveClient({ ws });
const decoders = new Map(); // subscription id -> {topic, decode}
const textDecoder = new TextDecoder();
let received = 0;
let stalled = false;
let lastState = null;
let gap = 0;

function decoderOf(channel) {
  if (channel.encoding === "json") {
    return (data) => JSON.parse(textDecoder.decode(data));
  }
  if (channel.encoding === "protobuf" && channel.schemaEncoding === "protobuf") {
    const bytes = Buffer.from(channel.schema, "base64");
    const set = descriptor.FileDescriptorSet.decode(bytes);
    const type = protobuf.Root.fromDescriptor(set).lookupType(channel.schemaName);
    return (data) =>
      type.toObject(type.decode(data), { longs: Number, enums: String, defaults: true });
  }
  throw new Error(`cannot decode ${channel.topic}: ${channel.encoding} / ${channel.schemaEncoding}`);
}

let finished = false;
function finish(code) {
  if (finished) return;
  finished = true;
  const last = mode === "stall" ? JSON.stringify({ stalled: received, gap }) + "\n" : "";
  // A pipe's writes are asynchronous: exit once every line is out.
  process.stdout.write(last, () => process.exit(code));
}

client.on("advertise", (channels) => {
  if (mode === "advertise") {
    const advertised = channels.map((c) => ({ topic: c.topic, encoding: c.encoding, schemaName: c.schemaName }));
    process.stdout.write(JSON.stringify({ advertised }) + "\n", () => process.exit(0));
    return;
  }
  for (const channel of channels) {
    if (wanted.length > 0 && !wanted.includes(channel.topic)) continue;
    const id = client.subscribe(channel.id);
    decoders.set(id, { topic: channel.topic, decode: decoderOf(channel) });
    process.stderr.write(`subscribed ${channel.topic} (${channel.encoding}, ${channel.schemaName})\n`);
  }
});

client.on("message", ({ subscriptionId, timestamp, data }) => {
  const d = decoders.get(subscriptionId);
  if (!d || finished) return;
  received += 1;
  if (mode === "stall") {
    if (d.topic === "/quadsim/state") {
      const t = Number(timestamp) * 1e-9;
      if (lastState !== null) gap = Math.max(gap, t - lastState);
      lastState = t;
    }
    if (!stalled) {
      stalled = true;
      // Stop reading: the TCP window closes and the server's queue fills.
      ws._socket.pause();
      setTimeout(() => {
        ws._socket.resume();
        setTimeout(() => {
          ws.terminate();
          finish(0);
        }, 1000);
      }, Number(seconds) * 1000);
    }
    return;
  }
  const message = d.decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
  process.stdout.write(JSON.stringify({ topic: d.topic, log_time: timestamp.toString(), message }) + "\n");
});

client.on("error", (e) => {
  process.stderr.write(`error: ${e && e.message ? e.message : e}\n`);
});
client.on("close", () => finish(0));
setTimeout(() => {
  ws.terminate();
  finish(0);
}, Number(seconds) * 1000 + (mode === "stall" ? 60000 : 0));
