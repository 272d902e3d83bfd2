#!/usr/bin/env node
// Recording and replay judged by the official JavaScript libraries (issue 19):
//  ours:   attentiond --fake --record, stopped by the socket op record_stop; @mcap/core's
//          McapIndexedReader (@mcap/support for lz4/zstd) reads the file: header (profile
//          ros2), every schema parses (@foxglove/rosmsg for ros2msg, JSON for jsonschema),
//          channels with offered_qos_profiles, statistics and per-channel counts equal to
//          what record_stop said was written, chunk and message indexes, every CDR message
//          of the small topics and one of each big one decodes (@foxglove/rosmsg2-serialization);
//          the file cut at 60 % reads with McapStreamReader up to the cut.
//  theirs: a rosbag2-style file written by @mcap/core's McapWriter (LaserScan, Odometry,
//          Image, PointCloud2 on a robot's topic names, wall-clock stamps) replays through
//          attentiond --replay with the topics mapped in the config: every message arrives.
//  bad:    a corrupt file and a truncated one: a clear error at start, or a replay up to the cut.
//   node record_check.js ATTENTIOND WORKDIR
// One line per check on stderr; exit 1 at the first failure.
"use strict";
const fs = require("fs");
const net = require("net");
const path = require("path");
const assert = require("assert");
const { spawn, spawnSync } = require("child_process");
const { parse } = require("@foxglove/rosmsg");
const { MessageWriter, MessageReader } = require("@foxglove/rosmsg2-serialization");
const { McapIndexedReader, McapStreamReader, McapWriter } = require("@mcap/core");
const { loadDecompressHandlers } = require("@mcap/support");

const [bin, work] = process.argv.slice(2);
if (!bin || !work) {
  console.error("usage: node record_check.js ATTENTIOND WORKDIR");
  process.exit(2);
}
const root = path.resolve(__dirname, "../..");
const msgdefs = path.join(__dirname, "node_modules/@foxglove/rosmsg-msgs-common/msgdefs/ros2humble");
const log = (s) => console.error("record_check.js: " + s);
const fail = (s) => {
  console.error("record_check.js: FAIL " + s);
  process.exit(1);
};
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
fs.mkdirSync(work, { recursive: true });

function definitions(type) {
  const [pkg, , name] = type.split("/");
  return parse(fs.readFileSync(path.join(msgdefs, pkg, "msg", name + ".msg"), "utf8"), { ros2: true });
}

// One request on the daemon's socket (docs/protocol.md: a greeting line, then one JSON line per request).
function ask(sock, req) {
  return new Promise((resolve, reject) => {
    const c = net.createConnection(sock);
    let buf = "";
    let greeted = false;
    c.on("data", (d) => {
      buf += d.toString();
      let i;
      while ((i = buf.indexOf("\n")) >= 0) {
        const line = buf.slice(0, i);
        buf = buf.slice(i + 1);
        const j = JSON.parse(line);
        if (!greeted && j.id === undefined) {
          greeted = true;
          c.write(JSON.stringify(req) + "\n");
          continue;
        }
        if (j.id === req.id) {
          c.end();
          resolve(j);
        }
      }
    });
    c.on("error", reject);
  });
}

async function waitForSocket(sock, ms) {
  for (let t = 0; t < ms; t += 200) {
    try {
      await ask(sock, { id: 0, op: "ping" });
      return;
    } catch (e) {
      await sleep(200);
    }
  }
  fail(`no daemon on ${sock} after ${ms} ms`);
}

function fileReadable(file) {
  const fd = fs.openSync(file, "r");
  return {
    size: async () => BigInt(fs.fstatSync(fd).size),
    read: async (off, len) => {
      const b = Buffer.alloc(Number(len));
      fs.readSync(fd, b, 0, Number(len), Number(off));
      return b;
    },
  };
}

async function judgeOurRecording(handlers) {
  const file = path.join(work, "ours.mcap"), sock = path.join(work, "rec.sock");
  fs.rmSync(file, { force: true });
  const d = spawn(bin, ["--fake", "--quiet", "--socket", sock, "--record", file, "--duration", "30"], { cwd: root, stdio: ["ignore", "ignore", "inherit"] });
  const exited = new Promise((r) => d.on("exit", (code) => r(code)));
  await waitForSocket(sock, 20000);
  await sleep(6000);
  const stop = await ask(sock, { id: 1, op: "record_stop" });
  if (!stop.ok) fail("record_stop: " + JSON.stringify(stop));
  d.kill("SIGTERM");
  if ((await exited) !== 0) fail("attentiond --record did not exit cleanly");
  const said = stop.result;
  log(`the daemon says it wrote ${said.messages} messages, ${said.bytes} bytes, ${said.lost} lost: ${JSON.stringify(said.channels)}`);

  const reader = await McapIndexedReader.Initialize({ readable: fileReadable(file), decompressHandlers: handlers });
  assert.strictEqual(reader.header.profile, "ros2");
  assert.strictEqual(reader.header.library, "attentiond");
  const readers = new Map();
  for (const [id, s] of reader.schemasById) {
    if (s.encoding === "ros2msg") {
      const defs = parse(new TextDecoder().decode(s.data), { ros2: true });
      readers.set(id, new MessageReader(defs));
    } else {
      assert.strictEqual(s.encoding, "jsonschema");
      JSON.parse(new TextDecoder().decode(s.data));
    }
  }
  assert.strictEqual(Number(reader.statistics.messageCount), said.messages);
  const topics = new Map();
  for (const [id, ch] of reader.channelsById) {
    topics.set(id, ch.topic);
    assert.ok(ch.metadata.get("offered_qos_profiles").includes("reliability"), ch.topic);
    const n = Number(reader.statistics.channelMessageCounts.get(id));
    if (n !== said.channels[ch.topic]) fail(`${ch.topic}: ${n} messages in the file, the daemon said ${said.channels[ch.topic]}`);
  }
  for (const t of ["/scan_low", "/scan_high", "/tof/points", "/camera/image_raw", "/odom", "/joint_states", "/attentiond/tracks"])
    if (!(said.channels[t] > 10)) fail(`${t}: only ${said.channels[t]} messages in 6 s`);
  // /diagnostics: the daemon's status once a second as diagnostic_msgs/DiagnosticArray
  const diagCh = [...reader.channelsById.values()].find((c) => c.topic === "/diagnostics");
  if (!diagCh || reader.schemasById.get(diagCh.schemaId).name !== "diagnostic_msgs/msg/DiagnosticArray" ||
      diagCh.messageEncoding !== "cdr")
    fail("no /diagnostics channel of diagnostic_msgs/msg/DiagnosticArray in cdr");
  if (!(said.channels["/diagnostics"] >= 3)) fail(`/diagnostics: only ${said.channels["/diagnostics"]} messages in 6 s (1 Hz)`);
  let diagOk = 0;
  assert.ok(reader.chunkIndexes.length > 0);
  for (const c of reader.chunkIndexes) assert.ok(c.messageIndexOffsets.size > 0);
  const bag = [...reader.metadataIndexes].map((m) => m.name);
  assert.ok(bag.includes("rosbag2") && bag.includes("attentiond.config"), bag.join(","));
  // rosbag2 (Iron and later) reads ROS_DISTRO from its "rosbag2" record
  const bagRecords = [];
  for await (const m of reader.readMetadata({ name: "rosbag2" })) bagRecords.push(m);
  assert.equal(bagRecords.length, 1);
  assert.equal(bagRecords[0].metadata.get("ROS_DISTRO"), "humble");
  const counts = {}, decodedBig = new Set();
  let allJoints = 0;
  for await (const m of reader.readMessages()) {
    const t = topics.get(m.channelId);
    counts[t] = (counts[t] || 0) + 1;
    const s = reader.channelsById.get(m.channelId).schemaId;
    if (readers.has(s)) {
      const big = t === "/tof/points" || t === "/camera/image_raw";
      if (big && decodedBig.has(t)) continue;
      const msg = readers.get(s).readMessage(m.data);
      if (t.startsWith("/scan")) assert.strictEqual(msg.ranges.length, 1081);
      if (t === "/camera/image_raw") assert.strictEqual(msg.data.length, msg.step * msg.height);
      if (t === "/tof/points") assert.strictEqual(msg.data.length, msg.row_step * msg.height);
      if (t === "/joint_states") {  // the valid joints (none before the drives are up)
        for (const n of msg.name) assert.ok(["torso_yaw", "neck_pan", "neck_tilt"].includes(n), n);
        if (msg.name.length === 3) allJoints++;
      }
      if (t === "/diagnostics") {  // one status per device, its level from its health
        const lv = { ok: 0, degraded: 1, failed: 2 };
        for (const x of msg.status) {
          const h = (x.values.find((kv) => kv.key === "health") || {}).value;
          assert.ok(h !== undefined && x.level === (h in lv ? lv[h] : 3), `${x.name}: level ${x.level}, health ${h}`);
        }
        const names = msg.status.map((x) => x.name);
        if (["laser_low", "laser_high", "tof", "colour", "odometry", "joints"].every((r) => names.includes("attentiond: " + r))) diagOk++;
      }
      if (big) decodedBig.add(t);
    } else {
      const j = JSON.parse(new TextDecoder().decode(m.data));
      assert.ok(t === "/attentiond/tracks" ? Array.isArray(j.tracks) : typeof j.event === "string", t);
    }
  }
  assert.deepStrictEqual(counts, said.channels);
  assert.ok(allJoints > 0, "no joint state with all three joints");
  assert.strictEqual(diagOk, said.channels["/diagnostics"], "every /diagnostics message names the six devices");
  log(`ok: @mcap/core reads our recording: ros2 profile, ${reader.schemasById.size} schemas parse, ${reader.channelsById.size} channels with QoS, ` +
      `${said.messages} messages = what record_stop said per channel, ${reader.chunkIndexes.length} chunks with message indexes, rosbag2 + config metadata, the messages decode`);

  // cut short, as by a crash
  const whole = fs.readFileSync(file);
  const cut = whole.subarray(0, Math.floor(whole.length * 0.6));
  const sr = new McapStreamReader({ decompressHandlers: handlers, validateCrcs: true });
  sr.append(cut);
  let got = 0, rec;
  while ((rec = sr.nextRecord())) if (rec.type === "Message") got++;
  if (!(got > 0 && got < said.messages)) fail(`cut file: ${got} messages of ${said.messages}`);
  assert.ok(!sr.done());
  fs.writeFileSync(path.join(work, "ours_cut.mcap"), cut);
  log(`ok: the recording cut at 60 % reads with McapStreamReader up to the cut: ${got} of ${said.messages} messages`);
}

// A rosbag2-style file as a ROS 2 robot's `ros2 bag record -s mcap` writes it.
async function writeRobotBag(file) {
  const chunks = [];
  let pos = 0n;
  const writable = { position: () => pos, write: async (b) => { chunks.push(Buffer.from(b)); pos += BigInt(b.byteLength); } };
  const w = new McapWriter({ writable, useStatistics: true, useChunks: true, useChunkIndex: true, useMessageIndex: true,
                             useSummaryOffsets: true, useMetadataIndex: true, chunkSize: 64 << 10 });
  await w.start({ profile: "ros2", library: "@mcap/core record_check.js" });
  const qos = "- history: 3\n  depth: 0\n  reliability: 2\n  durability: 2\n";
  const chan = async (type, topic) => {
    const [pkg, , name] = type.split("/");
    const schemaId = await w.registerSchema({ name: type, encoding: "ros2msg", data: fs.readFileSync(path.join(msgdefs, pkg, "msg", name + ".msg")) });
    return { id: await w.registerChannel({ schemaId, topic, messageEncoding: "cdr", metadata: new Map([["offered_qos_profiles", qos]]) }),
             writer: new MessageWriter(definitions(type)), n: 0 };
  };
  const scan = await chan("sensor_msgs/msg/LaserScan", "/base_scan");
  const odom = await chan("nav_msgs/msg/Odometry", "/wheel/odom");
  const image = await chan("sensor_msgs/msg/Image", "/head_camera/rgb/image_raw");
  const cloud = await chan("sensor_msgs/msg/PointCloud2", "/head_camera/depth/points");
  await w.addMetadata({ name: "rosbag2", metadata: new Map([["ROS_DISTRO", "jazzy"]]) });  // as rosbag2 (Jazzy) writes it
  const add = async (c, t, msg) => {
    await w.addMessage({ channelId: c.id, sequence: c.n++, logTime: t, publishTime: t, data: c.writer.writeMessage(msg) });
  };
  const t0 = 1734000000000000000n, w16 = 16, h12 = 12;
  const field = (name, offset) => ({ name, offset, datatype: 7, count: 1 });
  for (let i = 0; i < 160; i++) {  // 4 s: scans at 40 Hz, odometry at 20, camera and cloud at 10
    const t = t0 + BigInt(i) * 25000000n;
    const stamp = { sec: Number(t / 1000000000n), nanosec: Number(t % 1000000000n) };
    const ranges = new Float32Array(1081).map((_, k) => 3 + Math.sin(k / 50));
    await add(scan, t, { header: { stamp, frame_id: "base_laser" }, angle_min: -2.356, angle_max: 2.356, angle_increment: 0.004363,
                         time_increment: 1.7e-5, scan_time: 0.025, range_min: 0.02, range_max: 30, ranges, intensities: [] });
    if (i % 2 === 0) {
      const z = { x: 0, y: 0, z: 0 };
      await add(odom, t + 1n, { header: { stamp, frame_id: "odom" }, child_frame_id: "base_footprint",
                                pose: { pose: { position: { x: 0.01 * i, y: 0, z: 0 }, orientation: { x: 0, y: 0, z: 0, w: 1 } }, covariance: new Float64Array(36) },
                                twist: { twist: { linear: { x: 0.4, y: 0, z: 0 }, angular: z }, covariance: new Float64Array(36) } });
    }
    if (i % 4 === 0) {
      await add(image, t + 2n, { header: { stamp, frame_id: "head_camera_rgb_optical_frame" }, height: 48, width: 64, encoding: "rgb8",
                                 is_bigendian: 0, step: 192, data: new Uint8Array(48 * 192).fill(i % 255) });
      const data = new Float32Array(w16 * h12 * 4);
      for (let v = 0; v < h12; v++)
        for (let u = 0; u < w16; u++) {
          const zz = 2.0, k = (v * w16 + u) * 4;
          data[k] = (u - 7.5) * zz / 20; data[k + 1] = (v - 5.5) * zz / 20; data[k + 2] = zz; data[k + 3] = 100;
        }
      await add(cloud, t + 3n, { header: { stamp, frame_id: "head_camera_depth_optical_frame" }, height: h12, width: w16,
                                 fields: [field("x", 0), field("y", 4), field("z", 8), field("intensity", 12)], is_bigendian: false,
                                 point_step: 16, row_step: 16 * w16, data: new Uint8Array(data.buffer), is_dense: true });
    }
  }
  await w.end();
  fs.writeFileSync(file, Buffer.concat(chunks));
  return { scan: scan.n, odom: odom.n, image: image.n, cloud: cloud.n };
}

// attentiond --replay until every replayed device reached the end of the file (or 60 s).
async function replay(file, cfg) {
  const sock = path.join(work, "replay.sock");
  const d = spawn(bin, ["--replay", file, "--config", cfg, "--quiet", "--socket", sock, "--duration", "60"],
                  { cwd: root, stdio: ["ignore", "ignore", "pipe"] });
  let err = "";
  d.stderr.on("data", (b) => (err += b.toString()));
  const exited = new Promise((r) => d.on("exit", (code) => r(code)));
  await waitForSocket(sock, 30000);
  let st;
  for (let t = 0; t < 60000; t += 500) {
    st = await ask(sock, { id: 1, op: "status" });
    if (Object.values(st.result.drivers).every((x) => x.ended)) break;
    await sleep(500);
  }
  d.kill("SIGTERM");
  const code = await exited;
  return { st, code, err };
}

async function replayTheirs() {
  const file = path.join(work, "robot.mcap");
  const n = await writeRobotBag(file);
  const cfg = path.join(work, "replay.yaml");
  fs.writeFileSync(cfg, "daemon: {realtime: off}\nreplay:\n  topics: {laser_low: /base_scan, laser_high: '', tof: /head_camera/depth/points," +
                        " colour: /head_camera/rgb/image_raw, odometry: /wheel/odom, joints: ''}\n");
  const { st, code, err } = await replay(file, cfg);
  if (code !== 0) fail(`attentiond --replay robot.mcap exited ${code}: ${err}`);
  const dr = st.result.drivers;
  const want = { laser_low: n.scan, odometry: n.odom, colour: n.image, tof: n.cloud };
  for (const [role, count] of Object.entries(want)) {
    if (!dr[role] || dr[role].driver !== "mcap") fail(`${role} is not replayed: ${JSON.stringify(dr)}`);
    if (dr[role].samples !== count) fail(`${role}: ${dr[role].samples} samples replayed, ${count} written`);
    if (!dr[role].ended) fail(`${role} did not reach the end: ${JSON.stringify(dr[role])}`);
  }
  if (dr.laser_high || dr.joints) fail("a role without a topic was replayed");
  log(`ok: a rosbag2-style MCAP by @mcap/core's McapWriter replays through attentiond --replay: ${n.scan} LaserScan, ${n.odom} Odometry, ` +
      `${n.image} Image, ${n.cloud} PointCloud2 on mapped topics, every one read`);
  return cfg;
}

async function badInput(cfg) {
  const good = fs.readFileSync(path.join(work, "robot.mcap"));
  const corrupt = Buffer.from(good);
  for (let i = 0; i < 8; i++) corrupt[i] = 0x42;  // no magic
  fs.writeFileSync(path.join(work, "corrupt.mcap"), corrupt);
  const r = spawnSync(bin, ["--replay", path.join(work, "corrupt.mcap"), "--config", cfg, "--socket", path.join(work, "bad.sock"), "--duration", "3"],
                      { cwd: root, encoding: "utf8", timeout: 30000 });
  if (r.status === 0 || !/magic|MCAP/.test(r.stderr)) fail(`a corrupt file: exit ${r.status}, ${r.stderr}`);
  log(`ok: a corrupt file is refused at start: exit ${r.status}: ${r.stderr.trim().split("\n").pop()}`);
  fs.writeFileSync(path.join(work, "truncated.mcap"), good.subarray(0, Math.floor(good.length / 2)));
  const { st, code } = await replay(path.join(work, "truncated.mcap"), cfg);
  if (code !== 0) fail(`a truncated file: exit ${code}`);
  const low = st.result.drivers.laser_low;
  if (!(low.samples > 0 && low.samples < 160) || !low.ended) fail(`a truncated file: ${JSON.stringify(low)}`);
  log(`ok: a file cut in half replays up to the cut (${low.samples} of 160 scans; ${low.health}: ${low.reason}), the daemon runs to its end`);
}

(async () => {
  const handlers = await loadDecompressHandlers();
  await judgeOurRecording(handlers);
  const cfg = await replayTheirs();
  await badInput(cfg);
})().catch((e) => fail(e.stack || String(e)));
