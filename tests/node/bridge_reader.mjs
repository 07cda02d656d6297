// A client that reads what the live page reads, as fast as it comes, and does nothing with it but
// parse it: the bridge's share of a page's cost without a browser's (bench/live/page_latency.sh
// --clients readers). Subscribes to every camera image and annotations, tool paths and the JSON
// twins of TaskParameters, MetaParameters, TaskOutcome and ServiceStatus (including channels
// advertised later); after SECONDS prints one JSON line: messages and bytes per topic and the
// frame-to-receipt latencies (ms) of the images.
//
//   node bridge_reader.mjs ws://127.0.0.1:PORT SECONDS
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;
const [url, secondsText] = process.argv.slice(2);
if (!url || !secondsText) {
  console.error("usage: node bridge_reader.mjs ws://HOST:PORT SECONDS");
  process.exit(2);
}
const wanted = (topic) => /^\/camera\/.*\/(image\/compressed|annotations)$|^\/arm\/.*\/tool_paths$/.test(topic) ||
  ["json/TaskParameters", "json/MetaParameters", "json/TaskOutcome", "json/ServiceStatus"].includes(topic);
const topicOf = new Map();
const counts = {};
const latencies = [];
const decoder = new TextDecoder();
const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
client.on("error", (e) => { console.error(`bridge_reader: ${e?.message ?? e}`); process.exit(1); });
client.on("advertise", (channels) => {
  for (const c of channels) if (wanted(c.topic)) topicOf.set(client.subscribe(c.id), c.topic);
});
client.on("message", ({ subscriptionId, data }) => {
  const topic = topicOf.get(subscriptionId);
  if (!topic) return;
  const now = Date.now();
  const m = JSON.parse(decoder.decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength)));
  const c = (counts[topic] ??= { messages: 0, bytes: 0 });
  c.messages++;
  c.bytes += data.byteLength;
  if (typeof m.source_wall_time_ns === "number") latencies.push(now - m.source_wall_time_ns / 1e6);
});
setTimeout(() => {
  console.log(JSON.stringify({ counts, frame_latency_ms: latencies }));
  client.close();
  process.exit(0);
}, Number(secondsText) * 1000);
