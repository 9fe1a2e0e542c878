#!/usr/bin/env node
// Decodes every EdgeFlight message of an MCAP recording twice and requires the same values: with
// Foxglove's OMG-IDL decoder and the IDL schema stored in the file (what Foxglove shows), and with
// Foxglove's ROS 2 decoders and the generated ROS 2 package edgeflight_msgs (@foxglove/rosmsg parses
// the .msg files in ROS 2 mode, with their dependencies; @foxglove/rosmsg2-serialization reads the
// CDR), i.e. what ROS 2 tools read from a stack run with --ros2.
//
// usage: node verify_ros2.mjs FILE.mcap PACKAGE_DIR
// PACKAGE_DIR: the generated edgeflight_msgs (its msg/*.msg). Field names compare lower-cased (ROS 2
// allows only lower-case field names); every field of every message must be equal (64-bit integers
// as BigInt, floats bit for bit, byte sequences byte for byte, enums as their uint32 value) and the
// ROS 2 decoder must consume the whole sample (up to Fast DDS's zero padding to 4 bytes). Exit 0 and one line per topic when everything
// matches, 1 with the first difference otherwise.
import fs from "node:fs";
import path from "node:path";

import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader as IdlReader } from "@foxglove/omgidl-serialization";
import { parse as parseMsg } from "@foxglove/rosmsg";
import { MessageReader as Ros2Reader } from "@foxglove/rosmsg2-serialization";
import { McapStreamReader } from "@mcap/core";
import { decompress as zstdDecompress } from "fzstd";
import lz4 from "lz4js";

const PACKAGE = "edgeflight_msgs";
const SEPARATOR = "=".repeat(80);

class Mismatch extends Error {}
function fail(message) {
  throw new Mismatch(message);
}

// ROS 2's full definition text of a message: its .msg, then every message it uses, each after a
// "MSG: pkg/Type" separator (the layout rosbag2 and Foxglove's ROS 2 connection use).
const primitives = new Set(["bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32",
  "int64", "uint64", "float32", "float64", "string", "wstring"]);
function definitionText(dir, name) {
  const read = (n) => {
    const file = path.join(dir, "msg", `${n}.msg`);
    if (!fs.existsSync(file)) fail(`${file} missing: no ROS 2 message for ${n}`);
    return fs.readFileSync(file, "utf8");
  };
  const used = (text) =>
    text.split("\n")
      .map((l) => l.replace(/#.*/, "").trim())
      .filter((l) => l && !/^\S+\s+[A-Z0-9_]+\s*=/.test(l))
      .map((l) => l.split(/\s+/)[0].replace(/\[.*$/, "").replace(/<=.*$/, "").replace(`${PACKAGE}/`, ""))
      .filter((t) => !primitives.has(t));
  let text = read(name);
  const done = new Set([name]);
  const todo = used(text);
  while (todo.length > 0) {
    const dep = todo.shift();
    if (done.has(dep)) continue;
    done.add(dep);
    const depText = read(dep);
    text += `\n${SEPARATOR}\nMSG: ${PACKAGE}/${dep}\n${depText}`;
    todo.push(...used(depText));
  }
  return text;
}

const isList = (v) => Array.isArray(v) || ArrayBuffer.isView(v);

function compare(idl, ros, where) {
  if (isList(idl)) {
    if (!isList(ros)) fail(`${where}: OMG-IDL gives a list, ROS 2 gives ${typeof ros}`);
    if (idl.length !== ros.length) fail(`${where}: ${idl.length} elements (OMG-IDL), ${ros.length} (ROS 2)`);
    for (let k = 0; k < idl.length; k++) compare(idl[k], ros[k], `${where}[${k}]`);
    return;
  }
  if (idl !== null && typeof idl === "object") {
    if (ros === null || typeof ros !== "object" || isList(ros)) fail(`${where}: OMG-IDL gives a struct, ROS 2 does not`);
    const idlKeys = Object.keys(idl).map((k) => k.toLowerCase()).sort();
    const rosKeys = Object.keys(ros).sort();
    if (idlKeys.join(",") !== rosKeys.join(","))
      fail(`${where}: fields differ: OMG-IDL {${idlKeys.join(", ")}}, ROS 2 {${rosKeys.join(", ")}}`);
    for (const key of Object.keys(idl)) compare(idl[key], ros[key.toLowerCase()], where ? `${where}.${key}` : key);
    return;
  }
  if (typeof idl !== typeof ros) fail(`${where}: OMG-IDL gives ${typeof idl} ${String(idl)}, ROS 2 ${typeof ros} ${String(ros)}`);
  if (!Object.is(idl, ros)) fail(`${where}: OMG-IDL ${String(idl)}, ROS 2 ${String(ros)}`);
}

const decompressHandlers = {
  zstd: (buffer) => zstdDecompress(buffer),
  lz4: (buffer, size) => Uint8Array.from(lz4.decompress(buffer, Number(size))),
};

function main() {
  const [file, dir] = process.argv.slice(2);
  if (!file || !dir) {
    console.error("usage: node verify_ros2.mjs FILE.mcap PACKAGE_DIR");
    process.exit(2);
  }
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  reader.append(new Uint8Array(fs.readFileSync(file)));
  const schemas = new Map();
  const channels = new Map();
  const decoders = new Map(); // schema id -> {idl, ros}
  const counts = new Map(); // topic -> {type, n}
  const skipped = new Set();
  for (let record; (record = reader.nextRecord()); ) {
    if (record.type === "Schema") schemas.set(record.id, record);
    if (record.type === "Channel") channels.set(record.id, record);
    if (record.type !== "Message") continue;
    const channel = channels.get(record.channelId);
    const schema = channel && schemas.get(channel.schemaId);
    if (!schema || schema.encoding !== "omgidl") fail(`message on channel ${record.channelId} without an omgidl schema`);
    // Channels the recorder derives (foxglove::RawImage camera views) never were DDS samples.
    const m = /^edgeflight::msg::([A-Za-z0-9]+)$/.exec(schema.name);
    if (!m) {
      skipped.add(`${channel.topic} (${schema.name})`);
      continue;
    }
    let d = decoders.get(schema.id);
    if (!d) {
      const definitions = parseMsg(definitionText(dir, m[1]), { ros2: true });
      d = {
        idl: new IdlReader(schema.name, parseIDL(new TextDecoder().decode(schema.data))),
        ros: new Ros2Reader(definitions),
        rosName: `${PACKAGE}/msg/${m[1]}`,
      };
      decoders.set(schema.id, d);
    }
    const n = (counts.get(channel.topic)?.n ?? 0) + 1;
    const where = `${channel.topic} message ${n}`;
    const read = (reader, what) => {
      try {
        return reader.readMessage(record.data);
      } catch (error) {
        fail(`${where}: the ${what} decoder failed: ${error.message}`);
      }
    };
    const idlValue = read(d.idl, "OMG-IDL");
    const rosValue = read(d.ros, "ROS 2");
    // Fast DDS pads a sample to a multiple of 4 bytes with zeros (without marking it in the
    // encapsulation options); anything beyond that padding is a layout the ROS 2 side did not read.
    const used = d.ros.lastReadByteLength();
    const tail = record.data.subarray(used);
    if (tail.length >= 4 || record.data.length % 4 !== 0 || tail.some((b) => b !== 0))
      fail(`${where}: the ROS 2 decoder read ${used} of ${record.data.length} bytes`);
    compare(idlValue, rosValue, where);
    counts.set(channel.topic, { type: d.rosName, n });
  }
  if (!reader.done()) fail("the reader did not reach the end of the file");
  if (counts.size === 0) fail("no messages");
  for (const [topic, c] of [...counts].sort())
    console.log(`verify_ros2: OK ${topic} [${c.type}] ${c.n} messages`);
  for (const what of [...skipped].sort()) console.log(`verify_ros2: not an EdgeFlight type, not checked: ${what}`);
}

try {
  main();
} catch (error) {
  console.error(`verify_ros2: FAIL ${process.argv[2] ?? ""}: ${error instanceof Mismatch ? "" : "error: "}${error.message}`);
  process.exit(1);
}
