// Publishes through datethin-bridge as a Foxglove client does (@foxglove/ws-protocol's own client,
// clientPublish): advertises one client channel and sends one message on it every 100 ms, COUNT
// times, then waits a second for the server's status replies. Prints one JSON report on stdout
// (serverInfo's capabilities and supportedEncodings, the statuses received); exits 1 with the
// reason on stderr when it cannot connect.
//
//   node bridge_publish.mjs ws://127.0.0.1:PORT TOPIC ENCODING MESSAGE COUNT
//   (ENCODING json: MESSAGE is the JSON text; cdr: MESSAGE is the bytes in hex)
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;

const [url, topic, encoding, message, countText] = process.argv.slice(2);
if (!url || !topic || !encoding || message === undefined || !countText) {
  console.error("usage: node bridge_publish.mjs ws://HOST:PORT TOPIC ENCODING MESSAGE COUNT");
  process.exit(2);
}
const timer = setTimeout(() => fail("timed out after 20000 ms"), 20000);
function fail(why) {
  console.error(`bridge_publish: ${why}`);
  process.exit(1);
}

const bytes = encoding === "json"
  ? new TextEncoder().encode(message)
  : Uint8Array.from(message.match(/../g) ?? [], (h) => parseInt(h, 16));
const report = { capabilities: null, supportedEncodings: null, statuses: [], sent: 0 };
const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
client.on("error", (e) => fail(`client error: ${e?.message ?? e}`));
client.on("status", (s) => report.statuses.push(s));
client.on("serverInfo", (info) => {
  report.capabilities = info.capabilities;
  report.supportedEncodings = info.supportedEncodings ?? null;
  const channel = client.advertise({ topic, encoding, schemaName: `datethin::${topic}` });
  const send = () => {
    if (report.sent === Number(countText)) {
      setTimeout(() => {
        clearTimeout(timer);
        console.log(JSON.stringify(report));
        client.close();
        process.exit(0);
      }, 1000);
      return;
    }
    client.sendMessage(channel, bytes);
    report.sent++;
    setTimeout(send, 100);
  };
  setTimeout(send, 200);
});
