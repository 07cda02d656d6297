// A Foxglove WebSocket client made of Foxglove's own library (@foxglove/ws-protocol, over the `ws`
// package): connects to datethin-bridge, reads serverInfo and the advertised channels, subscribes to
// one topic (advertised at once or later), decodes its messages with the channel's own schema
// (@foxglove/omgidl-* for cdr, JSON.parse for json), unsubscribes and checks that the messages stop. Prints one JSON report on stdout; exits 1 with the reason on
// stderr when it cannot connect or times out.
//
//   node bridge_client.mjs ws://127.0.0.1:PORT TOPIC COUNT [TIMEOUT_MS]
import wsProtocol from "@foxglove/ws-protocol";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;

const [url, topic, countText, timeoutText] = process.argv.slice(2);
if (!url || !topic || !countText) {
  console.error("usage: node bridge_client.mjs ws://HOST:PORT TOPIC COUNT [TIMEOUT_MS]");
  process.exit(2);
}
const wanted = Number(countText);
const timer = setTimeout(() => fail(`timed out after ${timeoutText ?? 20000} ms`), Number(timeoutText ?? 20000));

function fail(why) {
  console.error(`bridge_client: ${why}`);
  process.exit(1);
}
// Decoded values as JSON: 64-bit integers as decimal strings, bytes by length.
function plain(value) {
  return JSON.parse(JSON.stringify(value, (_k, v) =>
    typeof v === "bigint" ? v.toString() : ArrayBuffer.isView(v) ? { bytes: v.byteLength } : v));
}

const report = { server: null, channels: [], subscribed: null, decoded: [], after_unsubscribe: 0, statuses: [] };
const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
let reader = null;
let subscription = null;
let stopping = false;  // unsubscribe sent
let unsubscribed = false;  // and 300 ms passed: from here no message may come

client.on("error", (e) => fail(`client error: ${e?.message ?? e}`));
client.on("close", () => { if (!unsubscribed) fail("the server closed the connection"); });
client.on("status", (s) => report.statuses.push(s));
client.on("serverInfo", (info) => { report.server = { name: info.name, capabilities: info.capabilities }; });
client.on("advertise", (channels) => {
  for (const c of channels)
    report.channels.push({ id: c.id, topic: c.topic, encoding: c.encoding, schemaName: c.schemaName, schemaEncoding: c.schemaEncoding });
  const channel = channels.find((c) => c.topic === topic);
  if (!channel || subscription !== null) return;
  reader = channel.encoding === "json"
    ? { readMessage: (bytes) => JSON.parse(new TextDecoder().decode(bytes)) }
    : new MessageReader(channel.schemaName, parseIDL(channel.schema));
  subscription = client.subscribe(channel.id);
  report.subscribed = { channel: channel.id, subscription };
  console.error("bridge_client: subscribed");
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  if (subscriptionId !== subscription) return;
  if (unsubscribed) { report.after_unsubscribe++; return; }
  if (stopping) return;
  const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  report.decoded.push({ receive_time_ns: timestamp.toString(), sample: plain(reader.readMessage(bytes)) });
  if (report.decoded.length < wanted) return;
  stopping = true;
  client.unsubscribe(subscription);
  // Messages already on the way may still come; after 300 ms none should.
  setTimeout(() => {
    unsubscribed = true;
    setTimeout(() => {
      clearTimeout(timer);
      console.log(JSON.stringify(report));
      client.close();
      process.exit(0);
    }, 700);
  }, 300);
});
