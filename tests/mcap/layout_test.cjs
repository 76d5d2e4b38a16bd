// Every topic and frame the Foxglove layout names exists in an export (in one of the bags given: a multibeam
// run and a laser run with images):
//   node layout_test.cjs tools/foxglove/seatwin-layout.json BAG.mcap [BAG.mcap ...]
// Topics: the keys of the 3D panels' `topics`, the Image panels' imageMode.imageTopic and the topic part of every
// Plot path ("/topic.field…"); frames: the 3D panels' followTf and `frame:` transform keys, against the child
// frames of /tf and /tf_static (and their roots).
"use strict";
const fs = require("fs");
const { McapIndexedReader } = require("@mcap/core");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");

async function main() {
  const [layoutPath, ...bagPaths] = process.argv.slice(2);
  const layout = JSON.parse(fs.readFileSync(layoutPath, "utf8"));
  const topics = new Set(), frames = new Set();
  for (const [id, cfg] of Object.entries(layout.configById)) {
    if (id.startsWith("3D!")) {
      Object.keys(cfg.topics ?? {}).forEach((t) => topics.add(t));
      if (cfg.followTf) frames.add(cfg.followTf);
      Object.keys(cfg.transforms ?? {}).forEach((k) => frames.add(k.replace(/^frame:/, "")));
    }
    if (id.startsWith("Image!")) topics.add(cfg.imageMode.imageTopic);
    if (id.startsWith("Plot!")) for (const p of cfg.paths) topics.add(/^(\/[^.]*)\./.exec(p.value)[1]);
    if (cfg.topicToRender) topics.add(cfg.topicToRender);  // (the diagnostics panels)
  }
  const inBags = new Set(), tfFrames = new Set();
  for (const bagPath of bagPaths) {
    const bytes = new Uint8Array(fs.readFileSync(bagPath));
    const reader = await McapIndexedReader.Initialize({
      readable: { size: async () => BigInt(bytes.length), read: async (o, s) => bytes.subarray(Number(o), Number(o + s)) },
    });
    const inBag = new Map([...reader.channelsById.values()].map((c) => [c.topic, c]));
    inBag.forEach((c, t) => inBags.add(t));
    const tfChannels = ["/tf", "/tf_static"].map((t) => inBag.get(t)).filter(Boolean);
    for (const ch of tfChannels) {
      const schema = reader.schemasById.get(ch.schemaId);
      const r = new MessageReader(parse(new TextDecoder().decode(schema.data), { ros2: true }));
      for await (const m of reader.readMessages({ topics: [ch.topic] }))
        for (const t of r.readMessage(m.data).transforms) tfFrames.add(t.child_frame_id), tfFrames.add(t.header.frame_id);
    }
  }
  let failures = 0;
  for (const t of topics) if (!inBags.has(t)) failures++, console.error(`FAIL: layout topic ${t} not in the export`);
  for (const f of frames) if (!tfFrames.has(f)) failures++, console.error(`FAIL: layout frame ${f} not on /tf or /tf_static`);
  console.log(`layout: ${topics.size + frames.size - failures} passed, ${failures} failed ` +
              `(${topics.size} topics, ${frames.size} frames)`);
  process.exit(failures === 0 ? 0 : 1);
}
main().catch((e) => { console.error("FAIL: " + e.stack); process.exit(1); });
