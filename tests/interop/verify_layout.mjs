#!/usr/bin/env node
// Checks a Foxglove layout against a real recording: every topic a panel names must be a channel
// of the file, and every message path must resolve, in the first message of its topic decoded as
// Foxglove decodes it, to a value the panel can show (a number for Plot panels). A panel type this
// check does not know fails, so no panel of the layout goes unchecked.
//
// usage: node verify_layout.mjs LAYOUT.json FILE.mcap      exit 0 when everything resolves
import fs from "node:fs";

import { fail, readRecording, run } from "./read_mcap.mjs";

// Foxglove's message path: a topic (quoted, or letters, digits, _ / -), then .field and [index]
// elements. Filters ({...}) and slices are not used by the layout and are refused here.
function parseMessagePath(path) {
  let i = 0;
  let topic;
  if (path[0] === '"') {
    let j = 1;
    topic = "";
    while (j < path.length && path[j] !== '"') {
      if (path[j] === "\\") j++;
      topic += path[j++];
    }
    if (path[j] !== '"') fail(`${path}: unterminated quoted topic`);
    i = j + 1;
  } else {
    const m = /^[a-zA-Z0-9_/-]+/.exec(path);
    if (!m) fail(`${path}: no topic name`);
    topic = m[0];
    i = m[0].length;
  }
  const elements = [];
  while (i < path.length) {
    const rest = path.slice(i);
    let m;
    if ((m = /^\.([a-zA-Z0-9_-]+)/.exec(rest))) elements.push({ field: m[1] });
    else if ((m = /^\[(-?[0-9]+)\]/.exec(rest))) elements.push({ index: Number(m[1]) });
    else fail(`${path}: cannot read '${rest}' (only .field and [index] are supported)`);
    i += m[0].length;
  }
  return { topic, elements };
}

function resolve(value, elements, path) {
  let v = value;
  for (const e of elements) {
    if (e.field !== undefined) {
      if (v === null || typeof v !== "object" || ArrayBuffer.isView(v) || Array.isArray(v) || !(e.field in v))
        fail(`${path}: no field '${e.field}' (fields here: ${v && typeof v === "object" ? Object.keys(v).join(", ") : typeof v})`);
      v = v[e.field];
    } else {
      if (!(Array.isArray(v) || ArrayBuffer.isView(v))) fail(`${path}: [${e.index}] on a value that is not a list`);
      const k = e.index < 0 ? v.length + e.index : e.index;
      if (k < 0 || k >= v.length) fail(`${path}: index ${e.index} outside a list of ${v.length}`);
      v = v[k];
    }
  }
  return v;
}

// -> [{panel, kind: "topic"|"path"|"plotPath", text}] for every topic and path the layout uses.
function referencesOf(layout) {
  const refs = [];
  for (const [panel, config] of Object.entries(layout.configById ?? {})) {
    const type = panel.split("!")[0];
    if (type === "Image") refs.push({ panel, kind: "image", text: config.imageMode?.imageTopic });
    else if (type === "Plot") for (const p of config.paths ?? []) refs.push({ panel, kind: "plotPath", text: p.value });
    else if (type === "StateTransitions") for (const p of config.paths ?? []) refs.push({ panel, kind: "path", text: p.value });
    else if (type === "RawMessages") refs.push({ panel, kind: "path", text: config.topicPath });
    else if (type === "Indicator") refs.push({ panel, kind: "path", text: config.path });
    else fail(`${panel}: panel type '${type}' is not checked by verify_layout.mjs`);
  }
  for (const r of refs) if (typeof r.text !== "string" || r.text === "") fail(`${r.panel}: no topic or path`);
  return refs;
}

run("verify_layout", async () => {
  const [layoutFile, file] = process.argv.slice(2);
  if (!layoutFile || !file) {
    console.error("usage: node verify_layout.mjs LAYOUT.json FILE.mcap");
    process.exit(2);
  }
  const layout = JSON.parse(fs.readFileSync(layoutFile, "utf8"));
  const refs = referencesOf(layout);
  const { channels, messages } = await readRecording(file);
  const first = new Map();
  for (const m of messages) if (!first.has(m.topic)) first.set(m.topic, m.value);
  const problems = [];
  for (const r of refs) {
    try {
      const { topic, elements } = parseMessagePath(r.text);
      if (!channels.has(topic)) fail(`${r.text}: topic '${topic}' is not a channel of the recording`);
      if (r.kind === "image" && channels.get(topic).schema !== "foxglove::RawImage")
        fail(`${r.text}: schema ${channels.get(topic).schema}, the Image panel needs foxglove::RawImage`);
      if (!first.has(topic)) fail(`${r.text}: no message on '${topic}'`);
      const v = resolve(first.get(topic), elements, r.text);
      if (r.kind === "plotPath" && typeof v !== "number" && typeof v !== "bigint" && typeof v !== "boolean")
        fail(`${r.text}: a Plot needs a number, this is ${typeof v}`);
    } catch (e) {
      problems.push(`${r.panel}: ${e.message}`);
    }
  }
  if (problems.length > 0) fail(`${layoutFile}: ${problems.length} of ${refs.length} references do not resolve:\n  ${problems.join("\n  ")}`);
  console.log(`verify_layout: OK ${layoutFile}: ${refs.length} topics and message paths of ${Object.keys(layout.configById).length} panels resolve in ${file}`);
});
