#!/usr/bin/env node
// Reads an EdgeFlight MCAP recording with the official MCAP TypeScript reader (@mcap/core: indexed
// reader with CRC validation, and the streaming reader), decodes every message with Foxglove's OMG-IDL
// parser and CDR MessageReader, and compares the result with EXPECTED.json exactly.
//
// usage: node verify_mcap.mjs FILE.mcap EXPECTED.json [--ignore-schema NAME]... [--records RECORDS.json]
// --ignore-schema: messages of that schema are read and decoded but not compared (the RawImage
// channels the recorder derives from StereoFrame: verify_images.mjs checks those).
// EXPECTED.json: [{"topic": str, "log_time": int ns, "publish_time": int ns, "value": {...}}, ...]
// --records RECORDS.json: {"metadata": [{"name": str, "values": {key: str}}],
//                           "attachments": [{"name": str, "media_type": str, "file": path}]}
// Each listed metadata record must be in the file with at least those key/value pairs (exactly),
// each listed attachment with that media type and the file's bytes, read by both readers (CRCs checked).
// Integers in EXPECTED.json are compared exactly (64-bit values as BigInt), floats as doubles, enums
// by name, NaN/Inf as null. Exit status 0 when everything matches, 1 with a message otherwise.
import fs from "node:fs";

import { crc32 } from "@foxglove/crc";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { decompress as zstdDecompress } from "fzstd";
import lz4 from "lz4js";

const USAGE = "usage: node verify_mcap.mjs FILE.mcap EXPECTED.json [--ignore-schema NAME]... [--records RECORDS.json]";

class Mismatch extends Error {}

function fail(message) {
  throw new Mismatch(message);
}

// --- JSON parser that keeps number literals as text, so 64-bit integers stay exact -------------
class Num {
  constructor(text) {
    this.text = text;
  }
}

function parseJsonExact(text) {
  let i = 0;
  const ws = () => {
    while (i < text.length && " \t\r\n".includes(text[i])) i++;
  };
  const value = () => {
    ws();
    const c = text[i];
    if (c === "{") {
      i++;
      const obj = {};
      ws();
      if (text[i] === "}") {
        i++;
        return obj;
      }
      for (;;) {
        ws();
        const key = string();
        ws();
        if (text[i++] !== ":") throw new Error(`JSON: expected ':' at ${i - 1}`);
        obj[key] = value();
        ws();
        const sep = text[i++];
        if (sep === "}") return obj;
        if (sep !== ",") throw new Error(`JSON: expected ',' or '}' at ${i - 1}`);
      }
    }
    if (c === "[") {
      i++;
      const arr = [];
      ws();
      if (text[i] === "]") {
        i++;
        return arr;
      }
      for (;;) {
        arr.push(value());
        ws();
        const sep = text[i++];
        if (sep === "]") return arr;
        if (sep !== ",") throw new Error(`JSON: expected ',' or ']' at ${i - 1}`);
      }
    }
    if (c === '"') return string();
    if (text.startsWith("true", i)) {
      i += 4;
      return true;
    }
    if (text.startsWith("false", i)) {
      i += 5;
      return false;
    }
    if (text.startsWith("null", i)) {
      i += 4;
      return null;
    }
    const m = /^-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?/.exec(text.slice(i, i + 64));
    if (!m) throw new Error(`JSON: unexpected character at ${i}`);
    i += m[0].length;
    return new Num(m[0]);
  };
  const string = () => {
    if (text[i] !== '"') throw new Error(`JSON: expected a string at ${i}`);
    let j = i + 1;
    while (j < text.length && text[j] !== '"') j += text[j] === "\\" ? 2 : 1;
    const s = JSON.parse(text.slice(i, j + 1));
    i = j + 1;
    return s;
  };
  const v = value();
  ws();
  if (i !== text.length) throw new Error(`JSON: trailing data at ${i}`);
  return v;
}

// --- comparison of a decoded message with the expected value, guided by the IDL definitions -------
function isIntegerText(text) {
  return /^-?[0-9]+$/.test(text);
}

function compareScalar(exp, act, field, path) {
  if (exp === null) {
    if (typeof act === "number" && !Number.isFinite(act)) return;
    fail(`${path}: expected NaN/Inf (null), got ${String(act)}`);
  }
  if (typeof exp === "boolean") {
    if (act !== exp) fail(`${path}: expected ${exp}, got ${String(act)}`);
    return;
  }
  if (typeof exp === "string") {
    if (field?.enumType != undefined && typeof act === "number") {
      const value = enumValues.get(field.enumType)?.get(exp);
      if (value === undefined) fail(`${path}: '${exp}' is not an enumerator of ${field.enumType}`);
      if (value !== act) fail(`${path}: expected ${exp} (${value}), got ${act}`);
      return;
    }
    if (act !== exp) fail(`${path}: expected ${JSON.stringify(exp)}, got ${JSON.stringify(act)}`);
    return;
  }
  if (exp instanceof Num) {
    if (typeof act === "bigint") {
      if (!isIntegerText(exp.text) || BigInt(exp.text) !== act) fail(`${path}: expected ${exp.text}, got ${act}`);
      return;
    }
    if (typeof act === "number") {
      if (Number(exp.text) !== act) fail(`${path}: expected ${exp.text}, got ${act}`);
      return;
    }
    if (typeof act === "boolean") fail(`${path}: expected number ${exp.text}, got boolean ${act}`);
    fail(`${path}: expected ${exp.text}, got ${String(act)}`);
  }
  fail(`${path}: unexpected expected-value ${JSON.stringify(exp)}`);
}

function compareValue(exp, act, field, path) {
  const isArrayField = field?.isArray === true;
  if (isArrayField && !Array.isArray(exp)) fail(`${path}: expected value must be a list`);
  if (Array.isArray(exp)) {
    if (!(Array.isArray(act) || ArrayBuffer.isView(act))) fail(`${path}: expected a list, got ${typeof act}`);
    if (act.length !== exp.length) fail(`${path}: expected ${exp.length} elements, got ${act.length}`);
    const element = field ? { ...field, isArray: false } : undefined;
    for (let k = 0; k < exp.length; k++) compareValue(exp[k], act[k], element, `${path}[${k}]`);
    return;
  }
  if (exp !== null && typeof exp === "object" && !(exp instanceof Num)) {
    if (act === null || typeof act !== "object") fail(`${path}: expected a struct, got ${String(act)}`);
    const typeName = field ? field.type : undefined;
    compareStruct(exp, act, typeName, path);
    return;
  }
  compareScalar(exp, act, field, path);
}

function compareStruct(exp, act, typeName, path) {
  const def = typeName ? structDefs.get(typeName) : undefined;
  const fields = new Map((def?.definitions ?? []).filter((f) => !f.isConstant).map((f) => [f.name, f]));
  const expKeys = Object.keys(exp).sort();
  const actKeys = Object.keys(act).sort();
  if (expKeys.join(",") !== actKeys.join(","))
    fail(`${path}: fields differ: expected {${expKeys.join(", ")}}, got {${actKeys.join(", ")}}`);
  for (const key of expKeys) compareValue(exp[key], act[key], fields.get(key), path ? `${path}.${key}` : key);
}

// --- MCAP reading -------------------------------------------------------------------------------
const decompressHandlers = {
  zstd: (buffer, size) => {
    const out = zstdDecompress(buffer);
    if (BigInt(out.length) !== size) fail(`zstd chunk decompressed to ${out.length} bytes, expected ${size}`);
    return out;
  },
  lz4: (buffer, size) => {
    const out = lz4.decompress(buffer, Number(size));
    if (BigInt(out.length) !== size) fail(`lz4 chunk decompressed to ${out.length} bytes, expected ${size}`);
    return Uint8Array.from(out);
  },
};

const structDefs = new Map();
const enumValues = new Map();
const readers = new Map(); // schema id -> MessageReader

function readerFor(schema) {
  let reader = readers.get(schema.id);
  if (reader) return reader;
  if (schema.encoding !== "omgidl") fail(`schema ${schema.name}: encoding '${schema.encoding}', expected 'omgidl'`);
  const defs = parseIDL(new TextDecoder().decode(schema.data));
  for (const d of defs) {
    if (d.aggregatedKind === "struct") structDefs.set(d.name, d);
    if (d.aggregatedKind === "module" && d.definitions.every((c) => c.isConstant))
      enumValues.set(d.name, new Map(d.definitions.map((c) => [c.name, c.value])));
  }
  if (!defs.some((d) => d.name === schema.name && d.aggregatedKind === "struct"))
    fail(`schema '${schema.name}' is not a struct defined in its own IDL text`);
  reader = new MessageReader(schema.name, defs);
  readers.set(schema.id, reader);
  return reader;
}

function decode(message, channel, schema, source) {
  if (!channel) fail(`${source}: message on unknown channel ${message.channelId}`);
  if (channel.messageEncoding !== "cdr") fail(`${channel.topic}: message encoding '${channel.messageEncoding}'`);
  if (!schema) fail(`${channel.topic}: channel has no schema`);
  return {
    topic: channel.topic,
    schema: schema.name,
    logTime: message.logTime,
    publishTime: message.publishTime,
    value: readerFor(schema).readMessage(message.data),
  };
}

async function readIndexed(bytes) {
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const out = [];
  for await (const message of reader.readMessages({ validateCrcs: true })) {
    const channel = reader.channelsById.get(message.channelId);
    out.push(decode(message, channel, channel && reader.schemasById.get(channel.schemaId), "indexed"));
  }
  // @mcap/core does not check the DataEnd CRC itself; do it here (0 means "not computed").
  if (reader.dataSectionCrc != undefined) {
    const actual = crc32(bytes.subarray(0, Number(reader.dataEndOffset)));
    if (actual !== reader.dataSectionCrc)
      fail(`data section CRC ${actual} does not match DataEnd's ${reader.dataSectionCrc}`);
  }
  if (reader.statistics && reader.statistics.messageCount !== BigInt(out.length))
    fail(`statistics say ${reader.statistics.messageCount} messages, indexed reader read ${out.length}`);
  return out;
}

function readStreaming(bytes) {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  reader.append(bytes);
  const schemas = new Map();
  const channels = new Map();
  const out = [];
  let sawFooter = false;
  for (let record; (record = reader.nextRecord()); ) {
    if (record.type === "Schema") schemas.set(record.id, record);
    else if (record.type === "Channel") channels.set(record.id, record);
    else if (record.type === "Message") {
      const channel = channels.get(record.channelId);
      out.push(decode(record, channel, channel && schemas.get(channel.schemaId), "streaming"));
    } else if (record.type === "Footer") sawFooter = true;
  }
  if (!reader.done()) fail("streaming reader did not reach the end of the file");
  if (!sawFooter) fail("streaming reader found no footer");
  return out;
}

function byTime(a, b) {
  if (a.logTime !== b.logTime) return a.logTime < b.logTime ? -1 : 1;
  if (a.topic !== b.topic) return a.topic < b.topic ? -1 : 1;
  if (a.publishTime !== b.publishTime) return a.publishTime < b.publishTime ? -1 : 1;
  return 0;
}

function compareAll(expected, actual, source) {
  if (actual.length !== expected.length)
    fail(`${source}: ${actual.length} messages in the file, ${expected.length} expected`);
  const sortedActual = [...actual].sort(byTime);
  for (let k = 0; k < expected.length; k++) {
    const e = expected[k];
    const a = sortedActual[k];
    const where = `${source} message ${k} (${e.topic} @ ${e.log_time.text})`;
    if (a.topic !== e.topic) fail(`${where}: topic is ${a.topic}`);
    if (a.logTime !== BigInt(e.log_time.text)) fail(`${where}: log_time is ${a.logTime}`);
    if (a.publishTime !== BigInt(e.publish_time.text)) fail(`${where}: publish_time is ${a.publishTime}, expected ${e.publish_time.text}`);
    compareStruct(e.value, a.value, a.schema, `${where}: value`);
  }
}

// Metadata and attachments of the file as each reader sees them, checked against RECORDS.json.
function compareRecords(expected, metadata, attachments, source) {
  for (const e of expected.metadata ?? []) {
    const candidates = metadata.filter((m) => m.name === e.name);
    if (candidates.length === 0) fail(`${source}: no metadata record '${e.name}' (have: ${metadata.map((m) => m.name).join(", ")})`);
    const why = [];
    const match = candidates.find((m) =>
      Object.entries(e.values ?? {}).every(([k, v]) => {
        if (!m.metadata.has(k)) return why.push(`no key '${k}'`), false;
        if (m.metadata.get(k) !== v) return why.push(`'${k}' is ${JSON.stringify(m.metadata.get(k)).slice(0, 200)}`), false;
        return true;
      }),
    );
    if (!match) fail(`${source}: metadata '${e.name}' does not hold the expected values: ${why.join("; ")}`);
  }
  for (const e of expected.attachments ?? []) {
    const a = attachments.find((x) => x.name === e.name);
    if (!a) fail(`${source}: no attachment '${e.name}' (have: ${attachments.map((x) => x.name).join(", ")})`);
    if (a.mediaType !== e.media_type) fail(`${source}: attachment '${e.name}' has media type '${a.mediaType}'`);
    const want = new Uint8Array(fs.readFileSync(e.file));
    if (a.data.length !== want.length || a.data.some((b, k) => b !== want[k]))
      fail(`${source}: attachment '${e.name}' (${a.data.length} bytes) differs from ${e.file} (${want.length} bytes)`);
  }
}

async function readIndexedRecords(bytes) {
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const metadata = [];
  for await (const m of reader.readMetadata()) metadata.push(m);
  const attachments = [];
  for await (const a of reader.readAttachments({ validateCrcs: true })) attachments.push(a);
  const stats = reader.statistics;
  if (stats && (stats.metadataCount !== metadata.length || stats.attachmentCount !== attachments.length))
    fail(`statistics count ${stats.metadataCount} metadata / ${stats.attachmentCount} attachments, ` +
         `the index gives ${metadata.length} / ${attachments.length}`);
  return { metadata, attachments };
}

function readStreamingRecords(bytes) {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  reader.append(bytes);
  const metadata = [];
  const attachments = [];
  for (let record; (record = reader.nextRecord()); ) {
    if (record.type === "Metadata") metadata.push(record);
    else if (record.type === "Attachment") attachments.push(record);
  }
  return { metadata, attachments };
}

async function main() {
  const [file, expectedFile, ...options] = process.argv.slice(2);
  const ignored = new Set();
  let recordsFile;
  for (let k = 0; k < options.length; k += 2) {
    if (!["--ignore-schema", "--records"].includes(options[k]) || options[k + 1] === undefined) {
      console.error(USAGE);
      process.exit(2);
    }
    if (options[k] === "--records") recordsFile = options[k + 1];
    else ignored.add(options[k + 1]);
  }
  if (!file || !expectedFile) {
    console.error(USAGE);
    process.exit(2);
  }
  const compared = (messages) => messages.filter((m) => !ignored.has(m.schema));
  const bytes = new Uint8Array(fs.readFileSync(file));
  const expected = parseJsonExact(fs.readFileSync(expectedFile, "utf8"));
  if (!Array.isArray(expected)) fail(`${expectedFile}: expected a JSON list`);
  for (const e of expected)
    if (!(e.log_time instanceof Num) || !(e.publish_time instanceof Num) || typeof e.topic !== "string")
      fail(`${expectedFile}: every entry needs topic, log_time, publish_time, value`);
  const sortedExpected = [...expected]
    .map((e) => ({ ...e, logTime: BigInt(e.log_time.text), publishTime: BigInt(e.publish_time.text) }))
    .sort(byTime);

  const indexed = await readIndexed(bytes);
  compareAll(sortedExpected, compared(indexed), "indexed");
  const streamed = readStreaming(bytes);
  compareAll(sortedExpected, compared(streamed), "streaming");
  const topics = [...new Set(indexed.map((m) => `${m.topic} (${m.schema})`))].sort();
  let records = "";
  if (recordsFile) {
    const want = JSON.parse(fs.readFileSync(recordsFile, "utf8"));
    const ix = await readIndexedRecords(bytes);
    compareRecords(want, ix.metadata, ix.attachments, "indexed");
    const st = readStreamingRecords(bytes);
    compareRecords(want, st.metadata, st.attachments, "streaming");
    if (st.metadata.length !== ix.metadata.length || st.attachments.length !== ix.attachments.length)
      fail(`the streaming reader finds ${st.metadata.length} metadata / ${st.attachments.length} attachments, ` +
           `the index ${ix.metadata.length} / ${ix.attachments.length}`);
    records = `; ${ix.metadata.length} metadata (${ix.metadata.map((m) => m.name).join(", ")}), ` +
              `${ix.attachments.length} attachments (${ix.attachments.map((a) => a.name).join(", ")})`;
  }
  const skipped = indexed.length - compared(indexed).length;
  console.log(`verify_mcap: OK ${file}: ${indexed.length} messages${skipped ? ` (${skipped} decoded, not compared)` : ""}, indexed + streaming, CRCs valid; ${topics.join(", ")}${records}`);
}

main().catch((error) => {
  console.error(`verify_mcap: FAIL ${process.argv[2] ?? ""}: ${error instanceof Mismatch ? "" : "error: "}${error.message}`);
  process.exit(1);
});
