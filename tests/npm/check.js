#!/usr/bin/env node
// Judges attentiond's CDR and MCAP code with the official JavaScript libraries
// (@foxglove/rosmsg, @foxglove/rosmsg2-serialization, @mcap/core, @mcap/support), on the
// fixtures `npm_fixtures write DIR` made, and writes fixtures of theirs for
// `npm_fixtures check DIR`. Pinned by package-lock.json; installed by tools/setup.d/npm.sh.
//   node check.js DIR
// One line per check on stderr; exit 1 at the first failure.
"use strict";
const fs = require("fs");
const path = require("path");
const assert = require("assert");
const { parse } = require("@foxglove/rosmsg");
const { MessageWriter, MessageReader } = require("@foxglove/rosmsg2-serialization");
const { McapIndexedReader, McapStreamReader, McapWriter } = require("@mcap/core");
const { loadDecompressHandlers } = require("@mcap/support");

const { script, plain, perturb, hex } = require("./script.js");
const { dir, log, fail } = script("check.js", "node check.js DIR  (after npm_fixtures write DIR)");
const msgdefs = path.join(__dirname, "node_modules/@foxglove/rosmsg-msgs-common/msgdefs/ros2humble");

// The official definitions: the .msg file as the package ships it (with its dependencies).
function definitions(type) {
  const [pkg, , name] = type.split("/");
  return parse(fs.readFileSync(path.join(msgdefs, pkg, "msg", name + ".msg"), "utf8"), { ros2: true });
}

const NUMERIC_ARRAY = { uint8: Uint8Array, int8: Int8Array, float32: Float32Array, float64: Float64Array };

// JSON value -> what MessageWriter takes (uint8[] as Uint8Array), by the definitions
function toJs(defs, def, value) {
  const out = {};
  for (const f of def.definitions) {
    if (f.isConstant) continue;
    let v = value[f.name];
    if (f.isComplex) {
      const sub = defs.find((d) => d.name === f.type);
      v = f.isArray ? v.map((e) => toJs(defs, sub, e)) : toJs(defs, sub, v);
    } else if (f.isArray && f.type === "uint8") {
      v = Uint8Array.from(v);
    }
    out[f.name] = v;
  }
  return out;
}




// The wire layout (non-constant fields: name, type, array) of a type in a distribution
function wireFields(dist, type) {
  const [pkg, , name] = type.split("/");
  const file = path.join(msgdefs, "..", dist, pkg, "msg", name + ".msg");
  if (!fs.existsSync(file)) return null;
  return parse(fs.readFileSync(file, "utf8"), { ros2: true }).map((d) => ({
    name: d.name,
    fields: d.definitions.filter((f) => !f.isConstant).map((f) => [f.name, f.type, f.isArray, f.arrayLength]),
  }));
}

function checkCdr() {
  const samples = JSON.parse(fs.readFileSync(path.join(dir, "cdr_ours.json"), "utf8"));
  const theirs = [];
  const types = new Set();
  for (const s of samples) {
    const defs = definitions(s.type);
    // our schema text parses to the same definitions as the official file
    // (ours also spells out builtin_interfaces/Time and Duration, as rosbag2 does; the
    // package's files leave them to the parser's built-in time types)
    const ours = new Map(parse(s.schema, { ros2: true }).map((d) => [d.name, d]));
    for (const d of defs) assert.deepStrictEqual(ours.get(d.name), d, `${s.type}: our schema text parses differently (${d.name})`);
    for (const name of ours.keys())
      if (!defs.some((d) => d.name === name) && !name.startsWith("builtin_interfaces/"))
        fail(`${s.type}: our schema text has ${name}, the .msg files do not`);
    const writer = new MessageWriter(defs);
    const reader = new MessageReader(defs);
    const bytes = writer.writeMessage(toJs(defs, defs[0], s.value));
    if (hex(bytes) !== s.hex)
      fail(`${s.type}: our CDR differs from MessageWriter's\n  ours   ${s.hex}\n  theirs ${hex(bytes)}`);
    const back = plain(reader.readMessage(Buffer.from(s.hex, "hex")));
    try {
      assert.deepStrictEqual(back, s.value);
    } catch (e) {
      fail(`${s.type}: MessageReader reads our bytes as ${JSON.stringify(back)}, we wrote ${JSON.stringify(s.value)}`);
    }
    const other = perturb(defs, defs[0], s.value);
    theirs.push({ type: s.type, value: other, hex: hex(writer.writeMessage(toJs(defs, defs[0], other))) });
    types.add(s.type);
  }
  for (const t of types)
    for (const dist of ["ros2iron", "ros2jazzy"])
      assert.deepStrictEqual(wireFields(dist, t), wireFields("ros2humble", t), `${t}: ${dist} differs from Humble on the wire`);
  fs.writeFileSync(path.join(dir, "cdr_theirs.json"), JSON.stringify(theirs));
  log(`ok: ${samples.length} CDR samples of ${types.size} types: our bytes equal MessageWriter's, MessageReader reads them back; our schema texts parse as the .msg files; Iron and Jazzy lay out every type as Humble`);
}

function fileReadable(file) {
  const buf = fs.readFileSync(file);
  return {
    size: async () => BigInt(buf.length),
    read: async (offset, length) => new Uint8Array(buf.buffer, buf.byteOffset + Number(offset), Number(length)),
  };
}

async function checkOurMcap(handlers) {
  const expect = JSON.parse(fs.readFileSync(path.join(dir, "ours_expect.json"), "utf8"));
  for (const f of expect.files) {
    const reader = await McapIndexedReader.Initialize({ readable: fileReadable(path.join(dir, f.file)), decompressHandlers: handlers });
    assert.strictEqual(reader.header.profile, "ros2");
    assert.strictEqual(reader.header.library, "attentiond");
    assert.ok(reader.statistics, `${f.file}: no statistics`);
    assert.strictEqual(Number(reader.statistics.messageCount), f.messages);
    assert.strictEqual(reader.chunkIndexes.length, f.chunks);
    assert.ok(reader.chunkIndexes.length > 1, `${f.file}: one chunk only`);
    for (const ci of reader.chunkIndexes) {
      assert.strictEqual(ci.compression, f.compression);
      assert.ok(ci.messageIndexOffsets.size > 0, `${f.file}: a chunk without message indexes`);
    }
    assert.ok(reader.dataSectionCrc !== undefined, `${f.file}: no data CRC`);
    assert.strictEqual(reader.metadataIndexes.length, 1);
    let md;
    for await (const m of reader.readMetadata({ name: "rosbag2" })) md = m;
    assert.ok(md && md.metadata.get("serialized_bag_info").includes("rosbag2_bagfile_information"));
    const decoders = new Map();
    for (const [id, s] of reader.schemasById) {
      assert.strictEqual(s.encoding, "ros2msg");
      decoders.set(id, new MessageReader(parse(new TextDecoder().decode(s.data), { ros2: true })));
    }
    const counts = {};
    for (const [, ch] of reader.channelsById) {
      assert.strictEqual(ch.messageEncoding, "cdr");
      counts[ch.topic] = 0;
    }
    let last = -1n;
    for await (const m of reader.readMessages()) {  // validates chunk CRCs
      const ch = reader.channelsById.get(m.channelId);
      counts[ch.topic]++;
      const msg = decoders.get(ch.schemaId).readMessage(m.data);
      if (ch.topic === "/scan_front") assert.strictEqual(msg.ranges.length, 541);
      if (ch.topic === "/attentiond/markers") assert.strictEqual(msg.markers[2].text, "person 2");
      assert.ok(m.logTime >= last, "messages out of order");
      last = m.logTime;
    }
    assert.deepStrictEqual(counts, f.counts);
    for (const [id, n] of reader.statistics.channelMessageCounts)
      assert.strictEqual(Number(n), f.counts[reader.channelsById.get(id).topic]);
    // the streaming reader reads the whole file too, summary included
    const stream = new McapStreamReader({ decompressHandlers: handlers, validateCrcs: true });
    stream.append(fs.readFileSync(path.join(dir, f.file)));
    let n = 0, rec;
    const kinds = new Set();
    while ((rec = stream.nextRecord())) { kinds.add(rec.type); if (rec.type === "Message") n++; }
    assert.ok(stream.done(), `${f.file}: the stream reader did not reach the end`);
    assert.strictEqual(n, f.messages);
    for (const k of ["Header", "Schema", "Channel", "Message", "MessageIndex", "ChunkIndex", "Statistics", "Metadata",
                     "MetadataIndex", "SummaryOffset", "DataEnd", "Footer"])
      assert.ok(kinds.has(k), `${f.file}: no ${k} record`);
    log(`ok: @mcap/core reads ${f.file} (${f.compression || "uncompressed"}): ${f.messages} messages in ${f.chunks} chunks, counts per topic, statistics, indexes, CRCs, rosbag2 metadata`);
  }
  // a file cut short: the streaming reader reads up to the cut, as ours does
  const cut = expect.cut;
  const stream = new McapStreamReader({ decompressHandlers: handlers, validateCrcs: true });
  stream.append(fs.readFileSync(path.join(dir, cut.file)));
  const counts = {};
  const topics = new Map();
  let rec;
  while ((rec = stream.nextRecord())) {
    if (rec.type === "Channel") topics.set(rec.id, rec.topic);
    if (rec.type === "Message") counts[topics.get(rec.channelId)] = (counts[topics.get(rec.channelId)] || 0) + 1;
  }
  assert.ok(!stream.done(), "the cut file reads as complete");
  assert.deepStrictEqual(counts, cut.counts);
  log(`ok: @mcap/core's stream reader reads the cut file up to the cut: ${cut.messages} messages, per topic as ours`);
}

async function writeTheirMcap(file, chunked) {
  const { compress, isLoaded } = require("@foxglove/wasm-zstd");
  await isLoaded;
  const chunks = [];
  let pos = 0n;
  const writable = { position: () => pos, write: async (b) => { chunks.push(Buffer.from(b)); pos += BigInt(b.byteLength); } };
  const w = new McapWriter({
    writable, useStatistics: true, useChunks: chunked, useChunkIndex: chunked, useMessageIndex: chunked,
    useSummaryOffsets: true, useMetadataIndex: true, chunkSize: 8192,
    compressChunk: (data) => ({ compression: "zstd", compressedData: compress(data, 3) }),
  });
  await w.start({ profile: "ros2", library: "@mcap/core check.js" });
  const schema = async (type) => {
    const [pkg, , name] = type.split("/");
    return w.registerSchema({ name: type, encoding: "ros2msg", data: fs.readFileSync(path.join(msgdefs, pkg, "msg", name + ".msg")) });
  };
  const qos = "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n";
  const scanCh = await w.registerChannel({ schemaId: await schema("sensor_msgs/msg/LaserScan"), topic: "/scan", messageEncoding: "cdr", metadata: new Map([["offered_qos_profiles", qos]]) });
  const odomCh = await w.registerChannel({ schemaId: await schema("nav_msgs/msg/Odometry"), topic: "/odom", messageEncoding: "cdr", metadata: new Map([["offered_qos_profiles", qos]]) });
  await w.addMetadata({ name: "rosbag2", metadata: new Map([["serialized_bag_info", "rosbag2_bagfile_information:\n  version: 8\n"]]) });
  const scanW = new MessageWriter(definitions("sensor_msgs/msg/LaserScan"));
  const odomW = new MessageWriter(definitions("nav_msgs/msg/Odometry"));
  const counts = { "/scan": 0, "/odom": 0 };
  for (let i = 0; i < 300; i++) {
    const t = 1700000000000000000n + BigInt(i) * 40000000n;
    const stamp = { sec: Number(t / 1000000000n), nanosec: Number(t % 1000000000n) };
    const scan = { header: { stamp, frame_id: "laser" }, angle_min: -2, angle_max: 2, angle_increment: 0.25, time_increment: 0,
                   scan_time: 0.025, range_min: 0.02, range_max: 30, ranges: new Float32Array(361).fill(i % 7), intensities: [] };
    await w.addMessage({ channelId: scanCh, sequence: i, logTime: t, publishTime: t, data: scanW.writeMessage(scan) });
    counts["/scan"]++;
    if (i % 3 === 0) {
      const z = { x: 0, y: 0, z: 0 };
      const od = { header: { stamp, frame_id: "odom" }, child_frame_id: "base_link",
                   pose: { pose: { position: { x: i, y: 0, z: 0 }, orientation: { x: 0, y: 0, z: 0, w: 1 } }, covariance: new Float64Array(36) },
                   twist: { twist: { linear: z, angular: z }, covariance: new Float64Array(36) } };
      await w.addMessage({ channelId: odomCh, sequence: i, logTime: t + 1n, publishTime: t + 1n, data: odomW.writeMessage(od) });
      counts["/odom"]++;
    }
  }
  await w.end();
  fs.writeFileSync(path.join(dir, file), Buffer.concat(chunks));
  log(`wrote ${file} with @mcap/core's McapWriter (${chunked ? "zstd chunks" : "no chunks"}): ${counts["/scan"] + counts["/odom"]} messages`);
  return { file, chunked, profile: "ros2", counts, scan_ranges: 361 };
}

(async () => {
  checkCdr();
  const handlers = await loadDecompressHandlers();
  await checkOurMcap(handlers);
  const files = [await writeTheirMcap("theirs.mcap", true), await writeTheirMcap("theirs_unchunked.mcap", false)];
  fs.writeFileSync(path.join(dir, "theirs_expect.json"), JSON.stringify({ files }));
})().catch((e) => fail(e.stack || String(e)));
