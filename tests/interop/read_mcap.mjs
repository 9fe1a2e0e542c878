// Shared by the Foxglove checks: every message of an MCAP file read with the official indexed
// reader (CRCs validated) and decoded with Foxglove's OMG-IDL parser and CDR MessageReader from the
// schema text stored in the file, as Foxglove itself decodes an omgidl/cdr recording.
import fs from "node:fs";

import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { McapIndexedReader } from "@mcap/core";
import { decompress as zstdDecompress } from "fzstd";
import lz4 from "lz4js";

export class CheckFailed extends Error {}

export function fail(message) {
  throw new CheckFailed(message);
}

const decompressHandlers = {
  zstd: (buffer) => zstdDecompress(buffer),
  lz4: (buffer, size) => Uint8Array.from(lz4.decompress(buffer, Number(size))),
};

// -> { channels: Map(topic -> {schema, schemaEncoding, messageEncoding, metadata}),
//      messages: [{topic, schema, logTime, value}] in log-time order }
export async function readRecording(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const readers = new Map();
  const channels = new Map();
  for (const channel of reader.channelsById.values()) {
    const schema = reader.schemasById.get(channel.schemaId);
    channels.set(channel.topic, {
      schema: schema?.name,
      schemaEncoding: schema?.encoding,
      messageEncoding: channel.messageEncoding,
      metadata: channel.metadata,
    });
  }
  const messages = [];
  for await (const message of reader.readMessages({ validateCrcs: true })) {
    const channel = reader.channelsById.get(message.channelId);
    const schema = channel && reader.schemasById.get(channel.schemaId);
    if (!schema) fail(`message on channel ${message.channelId} without a schema`);
    if (schema.encoding !== "omgidl" || channel.messageEncoding !== "cdr")
      fail(`${channel.topic}: schema encoding '${schema.encoding}', message encoding '${channel.messageEncoding}'`);
    let r = readers.get(schema.id);
    if (!r) {
      r = new MessageReader(schema.name, parseIDL(new TextDecoder().decode(schema.data)));
      readers.set(schema.id, r);
    }
    messages.push({ topic: channel.topic, schema: schema.name, logTime: message.logTime, value: r.readMessage(message.data) });
  }
  return { channels, messages };
}

export function run(name, main) {
  main().catch((error) => {
    console.error(`${name}: FAIL: ${error instanceof CheckFailed ? "" : "error: "}${error.message}`);
    process.exit(1);
  });
}
