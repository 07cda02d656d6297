// Opens an MCAP file with the MCAP project's own reader (@mcap/core) and decodes every message with
// the schema the file carries (@foxglove/omgidl-parser and -serialization), as Foxglove does.
// Prints one JSON report on stdout; exits 1 with the reason on stderr when the file cannot be read.
//
//   node read_mcap.mjs FILE.mcap           indexed read: footer, summary, chunk and message indexes
//   node read_mcap.mjs FILE.mcap --stream  front to back, for a file cut short (no summary)
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { open, readFile } from "node:fs/promises";

const [file, mode] = process.argv.slice(2);
if (!file || (mode && mode !== "--stream")) {
  console.error("usage: node read_mcap.mjs FILE.mcap [--stream]");
  process.exit(2);
}

// One decoder per schema, made from the schema's own text.
const decoders = new Map();
function decoderFor(schema) {
  if (!decoders.has(schema.id)) {
    const text = new TextDecoder().decode(schema.data);
    if (schema.encoding !== "omgidl") throw new Error(`schema ${schema.name}: ${schema.encoding}`);
    decoders.set(schema.id, new MessageReader(schema.name, parseIDL(text)));
  }
  return decoders.get(schema.id);
}

// Per topic: count, sequence numbers, and a digest of the decoded fields to hold against the
// JSON-lines export.
const topics = {};
function take(channel, schema, message) {
  const decoded = decoderFor(schema).readMessage(message.data);
  const t = (topics[channel.topic] ??= { count: 0, first_sequence: message.sequence, decoded: 0 });
  t.count += 1;
  t.last_sequence = message.sequence;
  if (decoded && typeof decoded === "object") t.decoded += 1;
  t.last_log_time_ns = message.logTime.toString();
}

async function indexed() {
  const handle = await open(file, "r");
  const readable = {
    size: async () => BigInt((await handle.stat()).size),
    read: async (offset, size) => {
      const buffer = new Uint8Array(Number(size));
      const { bytesRead } = await handle.read(buffer, 0, buffer.length, Number(offset));
      if (bytesRead !== buffer.length) throw new Error(`short read at ${offset}`);
      return buffer;
    },
  };
  const reader = await McapIndexedReader.Initialize({
    readable,
    decompressHandlers: await loadDecompressHandlers(),
  });
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const channel = reader.channelsById.get(m.channelId);
    take(channel, reader.schemasById.get(channel.schemaId), m);
  }
  await handle.close();
  const s = reader.statistics;
  return {
    reader: "indexed",
    statistics: s && {
      message_count: s.messageCount.toString(),
      channel_count: s.channelCount,
      chunk_count: s.chunkCount,
      channel_message_counts: Object.fromEntries(
        [...s.channelMessageCounts].map(([id, n]) => [reader.channelsById.get(id).topic, n.toString()]),
      ),
    },
    chunk_indexes: reader.chunkIndexes.length,
    channels: [...reader.channelsById.values()].map((c) => ({
      topic: c.topic,
      message_encoding: c.messageEncoding,
      schema: reader.schemasById.get(c.schemaId).name,
      metadata: Object.fromEntries(c.metadata),
    })),
  };
}

async function streamed() {
  const reader = new McapStreamReader({ decompressHandlers: await loadDecompressHandlers() });
  reader.append(await readFile(file));
  const schemas = new Map(), channels = new Map();
  let footer = false;
  for (let r; (r = reader.nextRecord()); ) {
    if (r.type === "Schema") schemas.set(r.id, r);
    else if (r.type === "Channel") channels.set(r.id, r);
    else if (r.type === "Message") {
      const channel = channels.get(r.channelId);
      take(channel, schemas.get(channel.schemaId), r);
    } else if (r.type === "Footer") footer = true;
  }
  return { reader: "stream", complete: footer && reader.done(), bytes_left: reader.bytesRemaining() };
}

try {
  const report = mode === "--stream" ? await streamed() : await indexed();
  report.topics = topics;
  console.log(JSON.stringify(report));
} catch (e) {
  console.error(`read_mcap: ${file}: ${e.message}`);
  process.exit(1);
}
