// Opens an MCAP file with the MCAP project's own reader (@mcap/core) and decodes every message with
// the schema the file carries (@foxglove/omgidl-parser and -serialization), as Foxglove does.
// Prints one JSON report on stdout; exits 1 with the reason on stderr when the file cannot be read.
//
//   node read_mcap.mjs FILE.mcap             indexed read: footer, summary, chunk and message indexes
//   node read_mcap.mjs FILE.mcap --stream    front to back, for a file cut short (no summary)
//   node read_mcap.mjs FILE.mcap [--stream] --against D
//                                            also hold every message, field by field, against
//                                            `recorder export`'s JSON lines in folder D
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { open, readFile } from "node:fs/promises";
import { existsSync, readFileSync } from "node:fs";
import { crc32 } from "node:zlib";

function parseArgs(args) {
  const out = { file: null, stream: false, againstDir: null };
  for (let i = 0; i < args.length; ++i) {
    if (args[i] === "--stream") out.stream = true;
    else if (args[i] === "--against" && i + 1 < args.length) out.againstDir = args[++i];
    else if (!out.file && !args[i].startsWith("--")) out.file = args[i];
    else return null;
  }
  return out.file ? out : null;
}
const parsed = parseArgs(process.argv.slice(2));
if (!parsed) {
  console.error("usage: node read_mcap.mjs FILE.mcap [--stream] [--against JSONL_DIR]");
  process.exit(2);
}
const { file, stream, againstDir } = parsed;

// ---- one normal form for a decoded message and for a JSON-lines sample -------------------------
// 64-bit integers as decimal strings, enums by name, floats by their IEEE-754 bits (NaN and the
// infinities by name), octet sequences by length and CRC-32; walked by the file's own schema.
let definitions = null;  // parseIDL of the schema text, by type name
function typeNamed(name) {
  return definitions.get(name);
}
function floatBits(x) {
  if (Number.isNaN(x)) return "NaN";
  if (!Number.isFinite(x)) return x > 0 ? "Infinity" : "-Infinity";
  const v = new DataView(new ArrayBuffer(8));
  v.setFloat64(0, x);
  return v.getBigUint64(0).toString(16);
}
function scalar(field, value, fromJson) {
  if (field.enumType) {
    if (fromJson) return value;
    const constant = typeNamed(field.enumType).definitions.find((c) => c.value === value);
    return constant ? constant.name : `enum ${value}`;
  }
  switch (field.type) {
    case "int64": case "uint64":
      return fromJson ? value.text : BigInt(value).toString();
    case "float64": case "float32": case "double": case "float":
      if (fromJson) return typeof value === "string" ? value : floatBits(Number(value.text));
      return floatBits(value);
    case "string":
      return value;
    case "bool": case "boolean":
      return value;
    default:
      return fromJson ? Number(value.text) : Number(value);
  }
}
function octets(value, fromJson) {
  const bytes = fromJson ? Buffer.from(value, "base64") : Buffer.from(value.buffer, value.byteOffset, value.byteLength);
  return { length: bytes.length, crc32: crc32(bytes) };
}
function normal(typeName, value, fromJson) {
  const out = {};
  for (const field of typeNamed(typeName).definitions) {
    if (field.isConstant) continue;
    const v = value[field.name];
    if (v === undefined) { out[field.name] = "<missing>"; continue; }
    const one = (x) => (field.isComplex ? normal(field.type, x, fromJson) : scalar(field, x, fromJson));
    if (field.isArray && (field.type === "uint8" || field.type === "octet") && !field.isComplex) {
      out[field.name] = typeof v === "string" && !fromJson ? v : octets(v, fromJson);
    } else if (field.isArray) {
      out[field.name] = Array.from(v, one);
    } else {
      out[field.name] = one(v);
    }
  }
  return out;
}

// A JSON parser that keeps each number's text (JSON.parse would round 64-bit integers).
function parseKeepingNumbers(text) {
  let i = 0;
  const ws = () => { while (" \t\n\r".includes(text[i])) i++; };
  const value = () => {
    ws();
    const c = text[i];
    if (c === "{") {
      i++; const o = {}; ws();
      if (text[i] === "}") { i++; return o; }
      for (;;) { ws(); const k = value(); ws(); i++; o[k] = value(); ws(); if (text[i++] === "}") return o; }
    }
    if (c === "[") {
      i++; const a = []; ws();
      if (text[i] === "]") { i++; return a; }
      for (;;) { a.push(value()); ws(); if (text[i++] === "]") return a; }
    }
    if (c === '"') {
      let j = i + 1;
      while (text[j] !== '"') j += text[j] === "\\" ? 2 : 1;
      const s = JSON.parse(text.slice(i, j + 1)); i = j + 1; return s;
    }
    if (text.startsWith("true", i)) { i += 4; return true; }
    if (text.startsWith("false", i)) { i += 5; return false; }
    if (text.startsWith("null", i)) { i += 4; return null; }
    const m = /^-?[0-9][0-9.eE+-]*/.exec(text.slice(i, i + 40));
    i += m[0].length;
    return { text: m[0] };
  };
  return value();
}

// Per topic, the export's lines in file order, and how far the comparison has got.
const against = new Map();
function expectedFor(topic) {
  if (!against.has(topic)) {
    const path = `${againstDir}/${topic}.jsonl`;
    const lines = existsSync(path) ? readFileSync(path, "utf8").split("\n").filter((l) => l) : [];
    against.set(topic, { lines, next: 0, compared: 0, mismatches: 0, first_mismatch: null });
  }
  return against.get(topic);
}
function compare(channel, schema, message, decoded) {
  if (!definitions) definitions = new Map(parseIDL(new TextDecoder().decode(schema.data)).map((d) => [d.name, d]));
  const e = expectedFor(channel.topic);
  const line = e.lines[e.next++];
  if (line === undefined) { e.mismatches++; e.first_mismatch ??= "more messages than lines"; return; }
  const j = parseKeepingNumbers(line);
  const got = normal(schema.name, decoded, false);
  const want = normal(schema.name, j.sample, true);
  if (channel.topic === "CameraFrame") { delete got.pixels; delete want.pixels; }  // a PNG file there
  const times = message.logTime.toString() === j.receive_time_ns.text &&
                BigInt(message.sequence) === BigInt(j.sample.header.sequence_number.text) % 4294967296n;
  const a = JSON.stringify(got), b = JSON.stringify(want);
  e.compared++;
  if (a !== b || !times) {
    e.mismatches++;
    e.first_mismatch ??= times ? { message: e.next - 1, mcap: a.slice(0, 400), jsonl: b.slice(0, 400) }
                               : { message: e.next - 1, reason: "log time or sequence differs" };
  }
}

// One decoder per schema, made from the schema's own text.
const decoders = new Map();
// omgidl schemas decode CDR; jsonschema ones (Foxglove's image types) parse JSON and must hold
// every property their schema names.
function decoderFor(schema) {
  if (!decoders.has(schema.id)) {
    const text = new TextDecoder().decode(schema.data);
    if (schema.encoding === "omgidl") {
      decoders.set(schema.id, new MessageReader(schema.name, parseIDL(text)));
    } else if (schema.encoding === "jsonschema") {
      const properties = Object.keys(JSON.parse(text).properties);
      decoders.set(schema.id, {
        readMessage(bytes) {
          const m = JSON.parse(new TextDecoder().decode(bytes));
          const missing = properties.filter((p) => !(p in m));
          if (missing.length) throw new Error(`${schema.name} lacks ${missing.join(", ")}`);
          return m;
        },
      });
    } else {
      throw new Error(`schema ${schema.name}: unknown encoding ${schema.encoding}`);
    }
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
  if (againstDir && channel.messageEncoding === "cdr") compare(channel, schema, message, decoded);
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
  const report = stream ? await streamed() : await indexed();
  report.topics = topics;
  if (againstDir) {
    for (const [topic, e] of against) if (e.next < e.lines.length) { e.mismatches++; e.first_mismatch ??= "fewer messages than lines"; }
    report.compared = Object.fromEntries([...against].map(([t, e]) => [t, { compared: e.compared, mismatches: e.mismatches, first_mismatch: e.first_mismatch }]));
  }
  console.log(JSON.stringify(report));
} catch (e) {
  console.error(`read_mcap: ${file}: ${e.message}`);
  process.exit(1);
}
