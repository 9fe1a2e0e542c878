#!/usr/bin/env node
// Checks the foxglove::RawImage channels `efctl record` writes beside each StereoFrame channel, as
// Foxglove's Image panel would read them: decoded with Foxglove's OMG-IDL decoder from the schema
// in the file, every image must be mono8 with step = width, carry its frame's stamp and frame_id,
// and hold exactly the left/right bytes of the StereoFrame with that stamp; every frame has both.
//
// usage: node verify_images.mjs FILE.mcap        exit 0 when everything matches, 1 otherwise
import { fail, readRecording, run } from "./read_mcap.mjs";

const CAMERAS = [
  { suffix: "left", field: "left", frameId: "stereo_left" },
  { suffix: "right", field: "right", frameId: "stereo_right" },
];

run("verify_images", async () => {
  const file = process.argv[2];
  if (!file) {
    console.error("usage: node verify_images.mjs FILE.mcap");
    process.exit(2);
  }
  const { channels, messages } = await readRecording(file);
  const stereoTopics = [...channels].filter(([, c]) => c.schema === "edgeflight::msg::StereoFrame").map(([t]) => t);
  if (stereoTopics.length === 0) fail(`${file}: no StereoFrame channel`);
  let checked = 0;
  for (const stereo of stereoTopics) {
    const frames = new Map(); // stamp_ns -> StereoFrame
    for (const m of messages) if (m.topic === stereo) frames.set(m.value.stamp_ns, m.value);
    for (const cam of CAMERAS) {
      const topic = `${stereo}/${cam.suffix}`;
      const channel = channels.get(topic);
      if (!channel) fail(`no channel ${topic} beside ${stereo}`);
      if (channel.schema !== "foxglove::RawImage" || channel.schemaEncoding !== "omgidl")
        fail(`${topic}: schema ${channel.schema} (${channel.schemaEncoding}), expected foxglove::RawImage (omgidl)`);
      const seen = new Set();
      for (const m of messages) {
        if (m.topic !== topic) continue;
        const img = m.value;
        const stamp = BigInt(img.timestamp.sec) * 1000000000n + BigInt(img.timestamp.nsec);
        const frame = frames.get(stamp);
        const where = `${topic} @ ${stamp}`;
        if (!frame) fail(`${where}: no StereoFrame with that stamp on ${stereo}`);
        if (img.encoding !== "mono8") fail(`${where}: encoding ${img.encoding}`);
        if (img.frame_id !== cam.frameId) fail(`${where}: frame_id ${img.frame_id}, expected ${cam.frameId}`);
        if (img.width !== frame.width_px || img.height !== frame.height_px)
          fail(`${where}: ${img.width}x${img.height}, frame is ${frame.width_px}x${frame.height_px}`);
        if (img.step !== img.width) fail(`${where}: step ${img.step}, width ${img.width}`);
        const want = frame[cam.field];
        if (img.data.length !== want.length) fail(`${where}: ${img.data.length} bytes, frame has ${want.length}`);
        for (let i = 0; i < want.length; i++)
          if (img.data[i] !== want[i]) fail(`${where}: byte ${i} is ${img.data[i]}, frame has ${want[i]}`);
        seen.add(stamp);
        checked++;
      }
      for (const stamp of frames.keys()) if (!seen.has(stamp)) fail(`${topic}: no image for frame stamp ${stamp}`);
    }
  }
  console.log(`verify_images: OK ${file}: ${checked} RawImage messages equal the StereoFrame bytes on ${stereoTopics.join(", ")}`);
});
