// Reads seatwin MCAP exports with the reference clients and checks them against their run directory.
//   node validate_export.cjs RUN_DIR BAG.mcap [OTHER.mcap ...]
// BAG is checked in full (below); each OTHER (the same run exported with other chunk compressions) gets the
// same record, CRC and summary checks, and its messages must be BAG's, byte for byte, in the same order.
// @mcap/core reads every record (stream reader, chunk CRCs checked), then the indexed reader checks the
// summary CRC and reads every message through the chunk and message indexes; the data-section CRC is
// recomputed with @foxglove/crc. Every message is decoded with @foxglove/rosmsg (the ros2msg schema) and
// @foxglove/rosmsg2-serialization (the CDR) and compared with the run's files. Exit 0 only if all pass.
"use strict";
const fs = require("fs");
const zlib = require("zlib");
const path = require("path");
const { McapStreamReader, McapIndexedReader } = require("@mcap/core");
const { crc32 } = require("@foxglove/crc");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");
const zstd = require("@foxglove/wasm-zstd");
const lz4 = require("@foxglove/wasm-lz4");

let failures = 0;
let checks = 0;
function check(ok, what) {
  checks++;
  if (!ok) {
    failures++;
    if (failures <= Number(process.env.VALIDATE_MAX_FAILURES ?? 20)) console.error("FAIL: " + what);
  }
}

function csvRows(file) {
  if (!fs.existsSync(file)) return [];
  const lines = fs.readFileSync(file, "utf8").trim().split("\n");
  const names = lines[0].split(",");
  return lines.slice(1).map((l) => {
    const f = l.split(",");
    const row = {};
    names.forEach((n, i) => (row[n] = f[i]));
    return row;
  });
}
function tumRows(file) {
  if (!fs.existsSync(file)) return [];
  return fs.readFileSync(file, "utf8").trim().split("\n").map((l) => l.split(" ").map(Number));
}
const ns = (t_s) => {
  const [a, b = ""] = t_s.split(".");
  return BigInt(a) * 1000000000n + BigInt((b + "000000000").slice(0, 9));
};
const stampNs = (h) => BigInt(h.stamp.sec) * 1000000000n + BigInt(h.stamp.nanosec ?? h.stamp.nsec);

function plyInfo(file) {
  const buf = fs.readFileSync(file);
  const end = buf.indexOf("end_header\n");
  const header = buf.subarray(0, end).toString("latin1");
  const count = Number(/element vertex (\d+)/.exec(header)[1]);
  const first = buf.readFloatLE(end + 11);  // x of vertex 0 (x is the first property)
  return { count, first };
}

async function readBag(bagPath, decompressHandlers) {
  const bytes = new Uint8Array(fs.readFileSync(bagPath));
  // 1. every record, in file order
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true, includeChunks: true });
  stream.append(bytes);
  const counts = {};
  let rec;
  let header, dataEnd, footer, statistics;
  const streamed = [];
  while ((rec = stream.nextRecord())) {
    counts[rec.type] = (counts[rec.type] ?? 0) + 1;
    if (rec.type === "Header") header = rec;
    if (rec.type === "DataEnd") dataEnd = rec;
    if (rec.type === "Footer") footer = rec;
    if (rec.type === "Statistics") statistics = rec;
    if (rec.type === "Message") streamed.push(rec);
  }
  check(stream.done(), "stream reader reached the trailing magic");
  check(header && header.profile === "ros2", "Header profile ros2");
  check(footer && dataEnd && statistics, "DataEnd, Statistics and Footer present");
  const dataEndOffset = Number(footer.summaryStart) - (1 + 8 + 4);
  check(crc32(bytes.subarray(0, dataEndOffset)) === dataEnd.dataSectionCrc, "data section CRC");
  for (const t of ["Chunk", "MessageIndex", "ChunkIndex", "SummaryOffset", "Schema", "Channel"])
    check((counts[t] ?? 0) > 0, "has " + t + " records");

  // 2. the summary, through the indexed reader (summary CRC checked by Initialize)
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const stats = indexed.statistics;
  check(stats.messageCount === BigInt(streamed.length), "statistics message count " + stats.messageCount);
  check(stats.chunkCount === counts.Chunk && indexed.chunkIndexes.length === counts.Chunk, "chunk count");
  check(stats.channelCount === indexed.channelsById.size && stats.schemaCount === indexed.schemasById.size, "counts");
  check(stats.attachmentCount === indexed.attachmentIndexes.length, "attachment count");
  const perChannel = new Map();
  let indexedCount = 0;
  let lastTime = -1n;
  for await (const m of indexed.readMessages()) {
    indexedCount++;
    perChannel.set(m.channelId, (perChannel.get(m.channelId) ?? 0n) + 1n);
    check(m.logTime >= lastTime, "indexed messages in log-time order");
    lastTime = m.logTime;
  }
  check(indexedCount === streamed.length, "indexed reader reads every message");
  for (const [id, n] of stats.channelMessageCounts) check(perChannel.get(id) === n, "channel " + id + " count");
  check(stats.messageStartTime === streamed[0].logTime, "statistics start time");
  return { indexed, streamed, counts };
}

async function main() {
  const [runDir, bagPath, ...others] = process.argv.slice(2);
  await zstd.isLoaded;
  await lz4.isLoaded;
  const decompressHandlers = {
    zstd: (buf, size) => zstd.decompress(buf, Number(size)),
    lz4: (buf, size) => lz4(buf, Number(size)),
  };
  const { indexed, streamed, counts } = await readBag(bagPath, decompressHandlers);

  // 3. decode every message with the Foxglove ROS 2 deserialiser
  const readers = new Map();
  for (const [id, ch] of indexed.channelsById) {
    const schema = indexed.schemasById.get(ch.schemaId);
    check(schema.encoding === "ros2msg" && ch.messageEncoding === "cdr", "ros2msg/cdr on " + ch.topic);
    check(ch.metadata.has("offered_qos_profiles"), "offered_qos_profiles on " + ch.topic);
    const defs = parse(new TextDecoder().decode(schema.data), { ros2: true });
    readers.set(id, { topic: ch.topic, type: schema.name, reader: new MessageReader(defs) });
  }
  const byTopic = {};
  for (const m of streamed) {
    const r = readers.get(m.channelId);
    const msg = r.reader.readMessage(m.data);
    (byTopic[r.topic] ??= []).push(msg);
    if (msg.header) check(stampNs(msg.header) === m.logTime, r.topic + " header stamp = log time");
  }
  compareWithRun(byTopic, runDir);
  console.log(`${path.basename(bagPath)}: ${streamed.length} messages, ${counts.Chunk} chunks, ` +
              `${Object.keys(byTopic).length} topics; ${checks - failures} passed, ${failures} failed`);
  // 4. the other compressions: the same messages, byte for byte
  const topicOf = (bag, m) => bag.indexed.channelsById.get(m.channelId).topic;
  for (const other of others) {
    const o = await readBag(other, decompressHandlers);
    check(o.streamed.length === streamed.length, other + ": message count");
    let same = 0;
    o.streamed.forEach((m, i) => {
      const a = streamed[i];
      if (a && m.logTime === a.logTime && topicOf(o, m) === topicOf({ indexed }, a) &&
          Buffer.compare(Buffer.from(m.data), Buffer.from(a.data)) === 0)
        same++;
    });
    check(same === streamed.length, `${other}: ${same} of ${streamed.length} messages equal to ${bagPath}'s`);
    console.log(`${path.basename(other)}: ${o.streamed.length} messages, ${o.counts.Chunk} chunks; same messages`);
  }
  console.log(`${checks - failures} passed, ${failures} failed`);
  process.exit(failures === 0 ? 0 : 1);
}

function compareWithRun(byTopic, runDir) {
  const dvl = csvRows(path.join(runDir, "sensors/dvl/dvl.csv"));
  check((byTopic["/dvl"] ?? []).length === dvl.length, "/dvl count = dvl.csv rows");
  dvl.forEach((row, i) => {
    const m = byTopic["/dvl"][i];
    if (row.valid !== "1") return check(m.twist.covariance[0] === -1, "/dvl invalid flagged");
    const v = m.twist.twist.linear;
    check(v.x === Number(row.vx_S_mps) && v.y === Number(row.vy_S_mps) && v.z === Number(row.vz_S_mps),
          `/dvl[${i}] velocity`);
    check(stampNs(m.header) === ns(row.t_s) && m.header.frame_id === "dvl", `/dvl[${i}] stamp and frame`);
    check(byTopic["/dvl/beams"][i].data[2] === Number(row.altitude_m), `/dvl/beams[${i}] altitude`);
  });
  const ahrs = csvRows(path.join(runDir, "sensors/ahrs/ahrs.csv"));
  check((byTopic["/imu"] ?? []).length === ahrs.length, "/imu count = ahrs.csv rows");
  const names = ahrs.length ? Object.keys(ahrs[0]) : [];
  ahrs.forEach((row, i) => {
    const imu = byTopic["/imu"][i], rpy = byTopic["/ahrs/rpy"][i].vector;
    check(rpy.x === Number(row[names[1]]) && rpy.y === Number(row[names[2]]) && rpy.z === Number(row[names[3]]),
          `/ahrs/rpy[${i}]`);
    const w = imu.angular_velocity;
    check(w.x === Number(row[names[4]]) && w.y === Number(row[names[5]]) && w.z === Number(row[names[6]]),
          `/imu[${i}] angular velocity`);
    // the orientation quaternion's yaw (Z-Y-X) is the AHRS yaw
    const q = imu.orientation;
    const yaw = Math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
    check(Math.abs(Math.atan2(Math.sin(yaw - rpy.z), Math.cos(yaw - rpy.z))) < 1e-9, `/imu[${i}] yaw`);
  });
  const depth = csvRows(path.join(runDir, "sensors/depth/depth.csv"));
  check((byTopic["/depth"] ?? []).length === depth.length, "/depth count");
  depth.forEach((row, i) => check(byTopic["/depth"][i].fluid_pressure === Number(row.pressure_pa), `/depth[${i}]`));
  const usbl = csvRows(path.join(runDir, "sensors/usbl/usbl.csv")).filter((r) => r.valid === "1");
  check((byTopic["/usbl"] ?? []).length === usbl.length, "/usbl count = valid fixes");
  usbl.forEach((row, i) => {
    const p = byTopic["/usbl"][i].point;
    check(p.x === Number(row.x_W_m) && p.y === Number(row.y_W_m) && p.z === Number(row.z_W_m), `/usbl[${i}]`);
  });
  for (const [topic, file] of [["/truth/odometry", "truth/trajectory.tum"], ["/dr/odometry", "est/dr.tum"],
                               ["/slam/odometry", "est/slam.tum"]]) {
    const rows = tumRows(path.join(runDir, file));
    check((byTopic[topic] ?? []).length === rows.length, topic + " count = " + file + " rows");
    rows.forEach((r, i) => {
      const p = byTopic[topic][i].pose.pose.position;
      check(p.x === r[1] && p.y === r[2] && p.z === r[3], `${topic}[${i}] position`);
    });
  }
  const vel = csvRows(path.join(runDir, "truth/velocity.csv"));
  check(vel.length === (byTopic["/truth/odometry"] ?? []).length, "/truth/odometry count = velocity.csv rows");
  vel.forEach((row, i) => {
    const tw = byTopic["/truth/odometry"][i].twist.twist;
    check(tw.linear.x === Number(row.u_mps) && tw.angular.z === Number(row.r_radps), `/truth/odometry[${i}] twist`);
  });
  const pings = byTopic["/mbes/points"] ?? [];
  const pingsPly = path.join(runDir, "sensors/mbes/pings.ply");
  check(fs.existsSync(pingsPly) === pings.length > 0, "/mbes/points present iff the run has pings");
  for (const [i, c] of pings.entries()) {
    check(c.height === 1 && c.point_step * c.width === c.data.length && c.fields.length === 11, `/mbes/points[${i}]`);
    const dv = new DataView(c.data.buffer, c.data.byteOffset, c.data.byteLength);
    // beam 0: z = r cos β, y = r sin β (fields x y z intensity range_m beam_angle_rad ...)
    const r = dv.getFloat32(16, true), b = dv.getFloat32(20, true);
    check(Math.abs(dv.getFloat32(8, true) - Math.fround(r * Math.cos(b))) <= 1e-5 * Math.max(1, r), "beam geometry");
  }
  for (const [topic, file] of [["/map/dr", "est/dr_map.ply"], ["/map/slam", "est/slam_map.ply"]]) {
    if (!fs.existsSync(path.join(runDir, file))) continue;
    const ply = plyInfo(path.join(runDir, file));
    const m = (byTopic[topic] ?? [])[0];
    check(m && m.width === ply.count, topic + " point count = " + file);
    if (m) check(new DataView(m.data.buffer, m.data.byteOffset).getFloat32(0, true) === ply.first, topic + " x[0]");
  }
  const tfStatic = (byTopic["/tf_static"] ?? [])[0];
  check(tfStatic && tfStatic.transforms.some((t) => t.child_frame_id === "world_ned"), "/tf_static map→world_ned");
  check((byTopic["/tf"] ?? []).length > 0, "/tf present");
  checkCovariances(byTopic, runDir);
  checkDetections(byTopic);
  checkGps(byTopic, runDir);
  checkDiagnostics(byTopic, runDir);
  checkStripes(byTopic, runDir);
  checkScans(byTopic, runDir);
  checkImages(byTopic, runDir);
}

// /mbes/points decoded: per ping its stamp, ping_index and per-beam valid flag and range
function pingsOf(byTopic) {
  return (byTopic["/mbes/points"] ?? []).map((c) => {
    const dv = new DataView(c.data.buffer, c.data.byteOffset, c.data.byteLength);
    const valid = [], range = [];
    for (let i = 0; i < c.width; i++) {
      valid.push(dv.getUint32(i * c.point_step + 32, true));
      range.push(dv.getFloat32(i * c.point_step + 16, true));
    }
    const index = c.width > 0 ? dv.getUint32(36, true) : -1;
    return { t: stampNs(c.header), index, valid, range };
  });
}

// /dr/odometry and /slam/odometry: the covariance of the submap whose ping span holds the stamp (est/submaps.csv,
// its upper triangle mirrored), all zeros elsewhere
function checkCovariances(byTopic, runDir) {
  const rows = csvRows(path.join(runDir, "est/submaps.csv"));
  if (!rows.length || rows[0].first_ping === undefined) return;
  const tOf = new Map(pingsOf(byTopic).map((p) => [p.index, p.t]));
  const spans = rows.map((r) => ({ first: tOf.get(Number(r.first_ping)), last: tOf.get(Number(r.last_ping)), r }));
  for (const [topic, prefix] of [["/dr/odometry", "P_dr"], ["/slam/odometry", "P"]]) {
    let with_cov = 0;
    for (const [i, m] of (byTopic[topic] ?? []).entries()) {
      const t = stampNs(m.header);
      const s = spans.find((x) => x.first <= t && t <= x.last);
      const c = m.pose.covariance;
      let ok = true;
      for (let a = 0; a < 6; a++)
        for (let b = 0; b < 6; b++) {
          const want = s ? Number(s.r[prefix + Math.min(a, b) + Math.max(a, b)]) : 0;
          ok &&= c[6 * a + b] === want;
        }
      check(ok, `${topic}[${i}] pose covariance = ${s ? "its submap's " + prefix : "0 (in no submap)"}`);
      with_cov += s ? 1 : 0;
    }
    check(with_cov > 0, `${topic}: ${with_cov} poses carry a submap covariance`);
  }
}

// /mbes/detections: one cloud per ping with its valid beams (the same ranges as /mbes/points), and per point
// the trace invariant of the Cartesian covariance: var_y + var_z = σ_r² + r² σ_β² (J P_δ Jᵀ rotates P_δ's axes)
function checkDetections(byTopic) {
  const pings = pingsOf(byTopic), det = byTopic["/mbes/detections"] ?? [];
  check(det.length === pings.length, "/mbes/detections: one message per ping");
  det.forEach((c, k) => {
    const p = pings[k];
    const beams = p.valid.map((v, i) => (v ? i : -1)).filter((i) => i >= 0);
    check(c.width === beams.length && c.fields.length === 13 && c.header.frame_id === "mbes",
          `/mbes/detections[${k}]: ${c.width} detections, ${beams.length} valid beams`);
    const dv = new DataView(c.data.buffer, c.data.byteOffset, c.data.byteLength);
    for (let j = 0; j < c.width; j++) {
      const f = (n) => dv.getFloat32(j * c.point_step + 4 * n, true);
      const beam = dv.getUint32(j * c.point_step + 44, true);
      const r = f(4), sr = f(6), sb = f(7);
      const trace = sr * sr + r * r * sb * sb;
      check(beam === beams[j] && r === p.range[beam] && Math.abs(f(8) + f(9) - trace) <= 1e-5 * trace + 1e-12 &&
            f(8) >= 0 && f(9) >= 0 && f(10) * f(10) <= f(8) * f(9) * (1 + 1e-5),
            `/mbes/detections[${k}] point ${j}`);
    }
  });
}

// /gps: one NavSatFix per gps.csv row; a fix: STATUS_FIX, latitude/longitude of x, y about the origin (0, 0)
// (the local-tangent-plane formula, written here from WGS-84's radii), σ² from calib; a dropout: NO_FIX, NaN
function checkGps(byTopic, runDir) {
  const rows = csvRows(path.join(runDir, "sensors/gps/gps.csv"));
  const gps = byTopic["/gps"] ?? [];
  check(gps.length === rows.length, `/gps: ${gps.length} messages for ${rows.length} gps.csv rows`);
  if (!rows.length) return;
  const calib = JSON.parse(fs.readFileSync(path.join(runDir, "calib/nominal.json"), "utf8"));
  const sigma = calib.noise.gps.horizontal_sigma_m;
  const a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f);
  const M = a * (1 - e2), N = a;  // at latitude 0
  rows.forEach((row, i) => {
    const m = gps[i];
    check(stampNs(m.header) === ns(row.t_s) && m.header.frame_id === "gps", `/gps[${i}] stamp and frame`);
    if (row.valid !== "1")
      return check(m.status.status === -1 && Number.isNaN(m.latitude) && m.position_covariance_type === 0,
                   `/gps[${i}] dropout`);
    const lat = (Number(row.x_W_m) / M) * (180 / Math.PI), lon = (Number(row.y_W_m) / N) * (180 / Math.PI);
    check(m.status.status === 0 && Math.abs(m.latitude - lat) < 1e-12 && Math.abs(m.longitude - lon) < 1e-12 &&
          Number.isNaN(m.altitude) && m.position_covariance_type === 2 &&
          m.position_covariance[0] === sigma * sigma && m.position_covariance[4] === sigma * sigma,
          `/gps[${i}] fix`);
  });
}

// /diagnostics: per sensor a status at its first record and at every change of validity (recomputed here from
// the CSVs and the decoded pings), and the run's warnings (manifest.json) as a final seatwin/run status
function checkDiagnostics(byTopic, runDir) {
  const diag = (byTopic["/diagnostics"] ?? []).map((m) => ({ t: stampNs(m.header), s: m.status[0] }));
  const transitions = (records) => {
    const out = [];
    let last = null, drops = 0;
    for (const { t, ok } of records) {
      if (ok === last) continue;
      if (!ok) drops++;
      out.push({ t, level: ok ? 0 : 1, drops });
      last = ok;
    }
    return out;
  };
  const fromCsv = (file) => csvRows(path.join(runDir, file)).map((r) => ({ t: ns(r.t_s), ok: r.valid === "1" }));
  const expected = {
    "seatwin/dvl": transitions(fromCsv("sensors/dvl/dvl.csv")),
    "seatwin/usbl": transitions(fromCsv("sensors/usbl/usbl.csv")),
    "seatwin/gps": transitions(fromCsv("sensors/gps/gps.csv")),
    "seatwin/mbes": transitions(pingsOf(byTopic).map((p) => ({ t: p.t, ok: p.valid.some((v) => v === 1) }))),
  };
  for (const [name, want] of Object.entries(expected)) {
    const got = diag.filter((d) => d.s.name === name);
    check(got.length === want.length &&
          got.every((d, k) => d.t === want[k].t && d.s.level === want[k].level &&
                              d.s.values[0].value === String(want[k].drops)),
          `/diagnostics ${name}: ${got.length} statuses, ${want.length} changes of validity expected`);
  }
  const manifest = path.join(runDir, "manifest.json");
  const run = diag.filter((d) => d.s.name === "seatwin/run");
  if (!fs.existsSync(manifest)) return check(run.length === 0, "/diagnostics: no seatwin/run without a manifest");
  const warnings = JSON.parse(fs.readFileSync(manifest, "utf8")).warnings;
  const last = diag[diag.length - 1];
  check(run.length === 1 && last.s.name === "seatwin/run" &&
        JSON.stringify(Object.fromEntries(last.s.values.map((v) => [v.key, Number(v.value)]))) ===
          JSON.stringify(warnings) && last.s.level === (Object.keys(warnings).length ? 1 : 0),
        "/diagnostics seatwin/run = manifest.json warnings");
}

// sensors/laser_scanner/stripes.bin read here from its layout (docs/dataset.md): magic SWLSTR1, per record
// t_ns int64, image_index uint64, scan_index uint32, step int32, n uint32, u_px, v_px, intensity_dn n × float32
function stripesOf(file) {
  if (!fs.existsSync(file)) return [];
  const b = fs.readFileSync(file);
  check(b.subarray(0, 8).toString("latin1") === "SWLSTR1\0", "stripes.bin magic");
  const out = [];
  for (let at = 8; at < b.length;) {
    const n = b.readUInt32LE(at + 24), f = (k, i) => b.readFloatLE(at + 28 + 4 * (k * n + i));
    const px = [];
    for (let i = 0; i < n; i++) px.push([f(0, i), f(1, i), f(2, i)]);
    out.push({ t: b.readBigInt64LE(at), image: b.readBigUInt64LE(at + 8), scan: b.readUInt32LE(at + 16),
               step: b.readInt32LE(at + 20), px });
    at += 28 + 12 * n;
  }
  return out;
}

// /laser/stripes: one PointCloud2 per stripes.bin record in the camera frame laser_scanner (a /tf_static
// child of base_link_frd), a point per pixel with u_px, v_px, intensity_dn (float32) and the counters
function checkStripes(byTopic, runDir) {
  const records = stripesOf(path.join(runDir, "sensors/laser_scanner/stripes.bin"));
  const msgs = byTopic["/laser/stripes"] ?? [];
  check(msgs.length === records.length, `/laser/stripes: ${msgs.length} messages for ${records.length} records`);
  if (!records.length) return;
  const tfStatic = byTopic["/tf_static"][0].transforms;
  check(tfStatic.some((t) => t.header.frame_id === "base_link_frd" && t.child_frame_id === "laser_scanner"),
        "/tf_static base_link_frd → laser_scanner");
  const want = [["u_px", 7], ["v_px", 7], ["intensity_dn", 7], ["image_index", 6], ["scan_index", 6], ["step", 5]];
  let pixels = 0;
  records.forEach((r, k) => {
    const m = msgs[k];
    if (!m) return;
    check(stampNs(m.header) === r.t && m.header.frame_id === "laser_scanner" && m.height === 1 &&
          m.width === r.px.length && m.point_step === 24 && m.data.length === 24 * r.px.length,
          `/laser/stripes[${k}] stamp, frame and size`);
    check(m.fields.length === want.length &&
          m.fields.every((f, i) => f.name === want[i][0] && f.datatype === want[i][1] && f.offset === 4 * i),
          `/laser/stripes[${k}] fields`);
    const dv = new DataView(m.data.buffer, m.data.byteOffset, m.data.byteLength);
    let same = true;
    r.px.forEach((p, i) => {
      const o = 24 * i;
      same &&= dv.getFloat32(o, true) === p[0] && dv.getFloat32(o + 4, true) === p[1] &&
               dv.getFloat32(o + 8, true) === p[2] && BigInt(dv.getUint32(o + 12, true)) === r.image &&
               dv.getUint32(o + 16, true) === r.scan && dv.getInt32(o + 20, true) === r.step;
    });
    check(same, `/laser/stripes[${k}] pixels`);
    pixels += r.px.length;
  });
  check(pixels > 0, "/laser/stripes: the run detected some stripe pixels");
}

// a binary little-endian PLY's vertex columns by name (float, double, int properties), read here from its header
function plyColumns(file) {
  const buf = fs.readFileSync(file);
  const end = buf.indexOf("end_header\n") + 11;
  const lines = buf.subarray(0, end).toString("latin1").split("\n");
  const rows = Number(/element vertex (\d+)/.exec(lines.join("\n"))[1]);
  const size = { float: 4, double: 8, int: 4 };
  const props = lines.filter((l) => l.startsWith("property ")).map((l) => l.split(" "));
  const step = props.reduce((n, p) => n + size[p[1]], 0);
  const cols = {};
  let offset = 0;
  for (const [, type, name] of props) {
    const o = offset, col = [];
    for (let i = 0; i < rows; i++) {
      const at = end + i * step + o;
      col.push(type === "float" ? buf.readFloatLE(at) : type === "double" ? buf.readDoubleLE(at) : buf.readInt32LE(at));
    }
    cols[name] = { type, col };
    offset += size[type];
  }
  return { rows, cols };
}

// /laser/points: one PointCloud2 per sensors/laser_scanner/scans/scan_NNNNNN.ply (docs/dataset.md), in
// laser_scanner, stamped with the first image of the scan (stripes.bin), every column of the PLY row for row and
// time = t_image − stamp (s, float32)
function checkScans(byTopic, runDir) {
  const dir = path.join(runDir, "sensors/laser_scanner/scans");
  const files = fs.existsSync(dir) ? fs.readdirSync(dir).filter((f) => /^scan_\d{6,}\.ply$/.test(f)).sort() : [];
  const msgs = byTopic["/laser/points"] ?? [];
  check(msgs.length === files.length, `/laser/points: ${msgs.length} messages for ${files.length} scan files`);
  const records = stripesOf(path.join(runDir, "sensors/laser_scanner/stripes.bin"));
  const floats = ["x", "y", "z", "u_px", "v_px", "intensity_dn", "cov_xx", "cov_xy", "cov_xz", "cov_yy", "cov_yz",
                  "cov_zz"];
  const names = [...floats, "image", "step", "time"];
  files.forEach((f, k) => {
    const m = msgs[k];
    if (!m) return;
    const scan = Number(/\d+/.exec(f)[0]);
    const images = records.filter((r) => r.scan === scan);
    const t0 = images.length ? images[0].t : -1n;
    const tOf = new Map(images.map((r) => [Number(r.image), r.t]));
    const ply = plyColumns(path.join(dir, f));
    check(stampNs(m.header) === t0 && m.header.frame_id === "laser_scanner" && m.width === ply.rows &&
          m.point_step === 4 * names.length, `/laser/points[${k}] (${f}) stamp, frame and size`);
    check(m.fields.map((x) => x.name).join() === names.join() &&
          m.fields.every((x, i) => x.offset === 4 * i && x.datatype === (i === 12 || i === 13 ? 5 : 7)),
          `/laser/points[${k}] fields`);
    const dv = new DataView(m.data.buffer, m.data.byteOffset, m.data.byteLength);
    let same = true;
    for (let i = 0; i < ply.rows; i++) {
      const o = i * m.point_step;
      floats.forEach((name, c) => (same &&= dv.getFloat32(o + 4 * c, true) === ply.cols[name].col[i]));
      const image = ply.cols.image.col[i];
      same &&= dv.getInt32(o + 48, true) === image && dv.getInt32(o + 52, true) === ply.cols.step.col[i];
      same &&= tOf.has(image) && dv.getFloat32(o + 56, true) === Math.fround(Number(tOf.get(image) - t0) * 1e-9);
    }
    check(same, `/laser/points[${k}] (${f}) points`);
  });
}

// a 16-bit grey, non-interlaced PNG decoded here (PNG spec: IHDR, IDAT zlib stream, per-row filter bytes 0-4
// over 2-byte pixels, big-endian samples): { width, height, value[] } row-major
function png16(file) {
  const b = fs.readFileSync(file);
  check(b.subarray(0, 8).equals(Buffer.from([137, 80, 78, 71, 13, 10, 26, 10])), `${file}: PNG signature`);
  let width = 0, height = 0, depth = 0, colour = 0, interlace = 0;
  const idat = [];
  for (let at = 8; at < b.length;) {
    const n = b.readUInt32BE(at), type = b.subarray(at + 4, at + 8).toString("latin1"), d = b.subarray(at + 8, at + 8 + n);
    if (type === "IHDR") [width, height, depth, colour, interlace] =
        [d.readUInt32BE(0), d.readUInt32BE(4), d[8], d[9], d[12]];
    if (type === "IDAT") idat.push(d);
    at += 12 + n;
  }
  check(depth === 16 && colour === 0 && interlace === 0, `${file}: 16-bit grey, not interlaced`);
  const raw = zlib.inflateSync(Buffer.concat(idat)), bpp = 2, stride = 2 * width;
  const rows = Buffer.alloc(stride * height);
  for (let v = 0; v < height; v++) {
    const f = raw[v * (stride + 1)], src = raw.subarray(v * (stride + 1) + 1, (v + 1) * (stride + 1));
    for (let i = 0; i < stride; i++) {
      const a = i >= bpp ? rows[v * stride + i - bpp] : 0, up = v > 0 ? rows[(v - 1) * stride + i] : 0;
      const c = v > 0 && i >= bpp ? rows[(v - 1) * stride + i - bpp] : 0;
      const p = a + up - c, pa = Math.abs(p - a), pb = Math.abs(p - up), pc = Math.abs(p - c);
      const pred = [0, a, up, (a + up) >> 1, pa <= pb && pa <= pc ? a : pb <= pc ? up : c][f];
      rows[v * stride + i] = (src[i] + pred) & 0xff;
    }
  }
  const value = new Array(width * height);
  for (let i = 0; i < width * height; i++) value[i] = rows.readUInt16BE(2 * i);
  return { width, height, value };
}

// /laser/image: one sensor_msgs/Image mono16 per row of sensors/laser_scanner/images/index.csv (written when the
// scenario asks for images), in laser_scanner, stamped as the stripes.bin record of that image, the PNG's
// values little-endian; the run's detections lie on bright columns of their image
function checkImages(byTopic, runDir) {
  const dir = path.join(runDir, "sensors/laser_scanner/images");
  const rows = csvRows(path.join(dir, "index.csv"));
  const msgs = byTopic["/laser/image"] ?? [];
  check(msgs.length === rows.length, `/laser/image: ${msgs.length} messages for ${rows.length} index rows`);
  const records = new Map(stripesOf(path.join(runDir, "sensors/laser_scanner/stripes.bin"))
                              .map((r) => [r.image, r]));
  rows.forEach((row, k) => {
    const m = msgs[k];
    if (!m) return;
    const img = png16(path.join(dir, row.file)), r = records.get(BigInt(row.image_index));
    check(r && r.t === ns(row.t_s) && stampNs(m.header) === r.t && m.header.frame_id === "laser_scanner",
          `/laser/image[${k}] stamp (the stripes record's) and frame`);
    check(m.encoding === "mono16" && m.is_bigendian === 0 && m.width === img.width && m.height === img.height &&
          m.step === 2 * img.width && m.data.length === 2 * img.value.length, `/laser/image[${k}] layout`);
    const dv = new DataView(m.data.buffer, m.data.byteOffset, m.data.byteLength);
    let same = true;
    for (let i = 0; i < img.value.length; i++) same &&= dv.getUint16(2 * i, true) === img.value[i];
    check(same, `/laser/image[${k}] pixels = ${row.file}`);
    // each detection: its pixel is the brightest of its row within ±4 px, and above the row's median
    let on = 0;
    for (const [u, v] of r ? r.px : []) {
      const at = (c) => img.value[v * img.width + Math.min(img.width - 1, Math.max(0, c))];
      const row = img.value.slice(v * img.width, (v + 1) * img.width).sort((a, b) => a - b);
      let best = -1;
      for (let c = Math.round(u) - 4; c <= Math.round(u) + 4; c++) best = Math.max(best, at(c));
      on += best > row[row.length >> 1];
    }
    check(!r || on === r.px.length, `/laser/image[${k}]: ${on} of ${r ? r.px.length : 0} detections on the stripe`);
  });
}

main().catch((e) => {
  console.error("FAIL: " + (e && e.stack ? e.stack : e));
  process.exit(1);
});
