#!/usr/bin/env node
// The Foxglove live view judged by independent clients (docs/liveview.md): Foxglove's own
// @foxglove/ws-protocol FoxgloveClient over `ws` connects to attentiond on simulated
// hardware (the demo scenario), lists the channels, subscribes to all of them and decodes
// every message with @foxglove/rosmsg2-serialization (the schemas the server advertises,
// parsed by @foxglove/rosmsg). Then:
//   * the persons it sees are the simulator's: while Alice stands at (2.0, 0.3) m
//     (config/scenarios/demo.yaml: she walks to [2.0, 0.3], turns and stands, ~7-10 s),
//     a person cylinder is there, and the command socket's `persons` agrees;
//   * setting a parameter through it changes the daemon (read back over the socket),
//     a value out of range is refused with the socket's message and changes nothing;
//   * the look-at command published as a PointStamped (JSON and CDR) reaches `look_at`;
//   * ten clients at once, one of them never reading: the reading ones keep getting
//     messages, the silent one loses big-channel frames (counted) and is then cut off,
//     and the tracker's loop times and rate are unchanged;
//   * bad input (not HTTP, HTTP without upgrade, no subprotocol, garbage JSON, a frame
//     with a reserved opcode, a message over max_incoming_kib) closes that connection
//     or is answered with an error status; the daemon stays up.
//   node liveview.js ATTENTIOND_BIN [WORKDIR]
// Progress on stderr; exit 1 at the first failure.
"use strict";
const fs = require("fs");
const os = require("os");
const net = require("net");
const path = require("path");
const { spawn } = require("child_process");
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader, MessageWriter } = require("@foxglove/rosmsg2-serialization");

const bin = process.argv[2];
if (!bin || bin === "--help") {
  console.error("usage: node liveview.js ATTENTIOND_BIN [WORKDIR]");
  process.exit(bin ? 0 : 2);
}
const work = process.argv[3] || fs.mkdtempSync(path.join(os.tmpdir(), "att-liveview-"));
fs.mkdirSync(work, { recursive: true });
const root = path.resolve(__dirname, "../..");
const log = (s) => console.error("liveview.js: " + s);
let daemon = null;
const fail = (s) => {
  console.error("liveview.js: FAIL " + s);
  if (daemon) daemon.kill("SIGKILL");
  process.exit(1);
};
const check = (cond, what) => {
  if (!cond) fail(what);
  log("ok " + what);
};
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
async function until(pred, ms, what) {
  const t0 = Date.now();
  while (!pred()) {
    if (Date.now() - t0 > ms) fail("timed out: " + what);
    await sleep(20);
  }
}
const median = (a) => {
  const s = [...a].sort((x, y) => x - y);
  return s.length ? s[Math.floor(s.length / 2)] : NaN;
};

// ---- the command socket (NDJSON) ----
class Ctl {
  constructor(sockPath) {
    this.next = 1;
    this.waiting = new Map();
    this.hello = null;
    this.buf = "";
    this.sock = net.connect(sockPath);
    this.sock.on("data", (d) => {
      this.buf += d.toString();
      let i;
      while ((i = this.buf.indexOf("\n")) >= 0) {
        const line = this.buf.slice(0, i);
        this.buf = this.buf.slice(i + 1);
        const j = JSON.parse(line);
        if (j.hello) this.hello = j;
        else if (j.id !== undefined && this.waiting.has(j.id)) {
          this.waiting.get(j.id)(j);
          this.waiting.delete(j.id);
        }
      }
    });
    this.sock.on("error", (e) => fail("command socket: " + e.message));
  }
  request(obj) {
    const id = this.next++;
    return new Promise((resolve) => {
      this.waiting.set(id, resolve);
      this.sock.write(JSON.stringify({ id, ...obj }) + "\n");
    });
  }
}

// ---- a Foxglove client that decodes everything it gets ----
class Viewer {
  constructor(port, name) {
    this.name = name;
    this.ws = new WebSocket(`ws://127.0.0.1:${port}`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
    this.client = new FoxgloveClient({ ws: this.ws });
    this.info = null;
    this.channels = [];
    this.subs = new Map();
    this.counts = {};
    this.total = 0;
    this.time = 0n;
    this.statuses = [];
    this.params = [];
    this.closed = false;
    this.decodeErrors = 0;
    this.onMessage = null;
    this.client.on("serverInfo", (i) => (this.info = i));
    this.client.on("status", (s) => this.statuses.push(s));
    this.client.on("time", (t) => (this.time = t.timestamp));
    this.client.on("parameterValues", (p) => this.params.push(p));
    this.client.on("close", () => (this.closed = true));
    this.client.on("error", () => {});
    this.client.on("advertise", (list) => {
      for (const ch of list) {
        this.channels.push(ch);
        const reader = ch.encoding === "cdr" ? new MessageReader(parse(ch.schema, { ros2: true })) : null;
        this.subs.set(this.client.subscribe(ch.id), { ch, reader });
      }
    });
    this.client.on("message", (m) => {
      const s = this.subs.get(m.subscriptionId);
      if (!s) return;
      let v;
      try {
        v = s.reader
          ? s.reader.readMessage(m.data)
          : JSON.parse(Buffer.from(m.data.buffer, m.data.byteOffset, m.data.byteLength).toString());
      } catch (e) {
        this.decodeErrors++;
        log(`${this.name}: cannot decode ${s.ch.topic}: ${e.message}`);
        return;
      }
      this.counts[s.ch.topic] = (this.counts[s.ch.topic] || 0) + 1;
      this.total++;
      if (this.onMessage) this.onMessage(s.ch.topic, v, m);
    });
  }
  simTime() {
    return Number(this.time) / 1e9;
  }
}

// one masked client frame (RFC 6455 5.3: client frames are masked)
function clientFrame(opcode, payload) {
  const mask = Buffer.from([0x12, 0x34, 0x56, 0x78]);
  const n = payload.length;
  const head = n < 126 ? Buffer.from([0x80 | opcode, 0x80 | n]) : Buffer.from([0x80 | opcode, 0x80 | 126, n >> 8, n & 255]);
  const body = Buffer.from(payload.map((b, i) => b ^ mask[i % 4]));
  return Buffer.concat([head, mask, body]);
}
function rawUpgrade(port, { protocol = true } = {}) {
  const sock = net.connect(port, "127.0.0.1");
  sock.write(
    "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n" +
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n" +
      (protocol ? "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n" : "") +
      "\r\n",
  );
  return sock;
}
function closedWithin(sock, ms) {
  return new Promise((resolve) => {
    const t = setTimeout(() => resolve(false), ms);
    sock.on("close", () => {
      clearTimeout(t);
      resolve(true);
    });
  });
}

async function main() {
  // the fake config with the live view on a free port and small per-client queues, so
  // that a client that never reads is cut off within seconds
  const cfg = path.join(work, "liveview.yaml");
  fs.writeFileSync(
    cfg,
    fs.readFileSync(path.join(root, "config/attentiond-fake.yaml"), "utf8") +
      "\nfoxglove:\n  enabled: true\n  address: 127.0.0.1\n  port: 0\n  max_clients: 16\n" +
      "  client_queue_messages: 64\n  client_queue_kib: 2048\n  client_hard_limit_kib: 4096\n  max_incoming_kib: 256\n",
  );
  const sockPath = path.join(work, "attentiond.sock");
  fs.rmSync(sockPath, { force: true });
  daemon = spawn(bin, ["--fake", "--config", cfg, "--socket", sockPath, "--quiet", "--duration", "120"], {
    stdio: ["ignore", "ignore", "pipe"],
  });
  let stderr = "";
  daemon.stderr.on("data", (d) => (stderr += d.toString()));
  daemon.on("exit", (code) => {
    if (daemon) fail(`attentiond exited early (${code}): ${stderr.slice(-2000)}`);
  });
  await until(() => fs.existsSync(sockPath), 20000, "the command socket");
  const ctl = new Ctl(sockPath);
  await until(() => ctl.hello, 5000, "the socket greeting");
  const st0 = await ctl.request({ op: "status" });
  const sink = st0.result.sinks.find((s) => s.name === "foxglove");
  check(sink && sink.state.port > 0, `the foxglove sink listens (port ${sink && sink.state.port})`);
  const port = sink.state.port;

  // ---- one viewer: channels, schemas, decoding ----
  const a = new Viewer(port, "A");
  await until(() => a.info && a.channels.length > 0, 5000, "serverInfo and advertise");
  check(a.info.sessionId === ctl.hello.run, "sessionId is this daemon run's id (" + a.info.sessionId + ")");
  for (const cap of ["time", "parameters", "parametersSubscribe", "clientPublish"])
    check(a.info.capabilities.includes(cap), "capability " + cap);
  const want = {
    "/scan_low": "sensor_msgs/msg/LaserScan",
    "/scan_high": "sensor_msgs/msg/LaserScan",
    "/tof/points": "sensor_msgs/msg/PointCloud2",
    "/colour/image/compressed": "sensor_msgs/msg/CompressedImage",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/persons": "visualization_msgs/msg/MarkerArray",
    "/gestures": "visualization_msgs/msg/MarkerArray",
    "/events": "rcl_interfaces/msg/Log",
    "/joint_states": "sensor_msgs/msg/JointState",
    "/odom": "nav_msgs/msg/Odometry",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
  };
  for (const [topic, type] of Object.entries(want)) {
    const ch = a.channels.find((c) => c.topic === topic);
    check(ch && ch.schemaName === type && ch.encoding === "cdr" && ch.schemaEncoding === "ros2msg",
          `channel ${topic} is ${type} in CDR with a ros2msg schema`);
  }
  // the layout in the tree names only channels the server has
  const layout = JSON.parse(fs.readFileSync(path.join(root, "config/foxglove/attentiond-layout.json"), "utf8"));
  const named = [];
  for (const cfg of Object.values(layout.configById)) {
    named.push(...Object.keys(cfg.topics || {}));
    if (cfg.imageMode && cfg.imageMode.imageTopic) named.push(cfg.imageMode.imageTopic);
    if (cfg.topicToRender) named.push(cfg.topicToRender);
  }
  check(named.length >= 7 && named.every((t) => a.channels.some((c) => c.topic === t)),
        "config/foxglove/attentiond-layout.json shows advertised channels only: " + named.join(" "));
  check(layout.configById["3D!attentiond"].publish.pointTopic === "/clicked_point", "its 3D panel publishes points on /clicked_point");

  // collect what the simulator's persons look like on /persons, and sample content
  const seen = { alice: 0, windowMsgs: 0, scan: null, cloud: null, image: null, tf: null, log: null, body: false, diag: null };
  a.onMessage = (topic, v) => {
    const t = a.simTime();
    if (topic === "/persons" && t > 7.5 && t < 9.5) {
      seen.windowMsgs++;
      const near = v.markers.some(
        (m) => m.ns === "persons" && m.action === 0 && Math.hypot(m.pose.position.x - 2.0, m.pose.position.y - 0.3) < 0.4,
      );
      if (near) seen.alice++;
    }
    if (topic === "/scan_low") seen.scan = v;
    if (topic === "/tof/points") seen.cloud = v;
    if (topic === "/colour/image/compressed") seen.image = v;
    if (topic === "/events") seen.log = v;
    if (topic === "/diagnostics") seen.diag = v;
    if (topic === "/tf") {
      seen.tf = v;
      if (v.transforms.some((x) => x.child_frame_id.startsWith("body_"))) seen.body = true;
    }
  };
  await until(() => a.simTime() > 9.6, 30000, "simulated time 9.6 s (Time messages)");
  check(a.decodeErrors === 0, `every message decoded (${a.total} so far)`);
  check(seen.windowMsgs > 10 && seen.alice >= 0.9 * seen.windowMsgs,
        `Alice's cylinder at (2.0, 0.3) +- 0.4 m in ${seen.alice} of ${seen.windowMsgs} /persons messages at 7.5-9.5 s`);
  const persons = (await ctl.request({ op: "persons" })).result.persons;
  check(persons.some((p) => Math.hypot(p.position_m[0] - 2.0, p.position_m[1] - 0.3) < 0.5),
        "the socket's persons has her there too");
  check(seen.body, "/tf has a body_<id> frame per track");
  check(seen.scan && seen.scan.ranges.length > 100 && seen.scan.header.frame_id === "laser_low", "/scan_low ranges in laser_low");
  check(seen.cloud && seen.cloud.width * seen.cloud.height * seen.cloud.point_step === seen.cloud.data.length &&
        seen.cloud.fields.map((f) => f.name).join() === "x,y,z,intensity", "/tof/points is an organised x,y,z,intensity cloud");
  check(seen.image && seen.image.format === "jpeg" && seen.image.data[0] === 0xff && seen.image.data[1] === 0xd8,
        "/colour/image/compressed is a JPEG");
  check(seen.log && seen.log.msg.includes("person"), "/events carries the event lines: " + (seen.log && seen.log.msg));
  {
    // /diagnostics decoded with its advertised diagnostic_msgs/DiagnosticArray schema: one
    // status per device as the socket's status has it, the level from its health
    const st = (await ctl.request({ op: "status" })).result;
    const d = seen.diag;
    const lv = { ok: 0, degraded: 1, failed: 2 };
    const names = d ? d.status.map((x) => x.name) : [];
    check(d && Object.keys(st.drivers).every((r) => names.includes("attentiond: " + r)) && d.status.length === Object.keys(st.drivers).length,
          "/diagnostics has one DiagnosticStatus per device: " + names.join(", "));
    check(d && d.status.every((x) => {
      const h = (x.values.find((kv) => kv.key === "health") || {}).value;
      return h !== undefined && x.level === (h in lv ? lv[h] : 3) && x.message.startsWith(h);
    }), "each status's level and message are its device's health");
    const low = d && d.status.find((x) => x.name === "attentiond: laser_low");
    check(low && low.hardware_id === "sim" && low.values.some((kv) => kv.key === "samples" && Number(kv.value) > 0),
          "laser_low: driver sim, samples counted: " + JSON.stringify(low && low.values));
  }
  for (const topic of ["/scan_low", "/scan_high", "/tf", "/persons", "/joint_states", "/odom", "/diagnostics", "/tof/points",
                       "/colour/image/compressed", "/events"])
    check((a.counts[topic] || 0) > 0, `${topic}: ${a.counts[topic] || 0} messages`);

  // ---- parameters ----
  a.client.getParameters([], "all");
  await until(() => a.params.some((p) => p.id === "all"), 5000, "getParameters");
  const all = a.params.find((p) => p.id === "all").parameters;
  check(all.some((p) => p.name === "gaze.weights.angle") && all.every((p) => p.name !== "daemon.socket"),
        `getParameters lists the ${all.length} live keys`);
  a.client.subscribeParameterUpdates(["gaze.weights.angle"]);
  a.client.setParameters([{ name: "gaze.weights.angle", value: 2.5 }], "set1");
  await until(() => a.params.some((p) => p.id === "set1"), 5000, "setParameters reply");
  check(a.params.find((p) => p.id === "set1").parameters[0].value === 2.5, "setParameters answers with the new value");
  let got = await ctl.request({ op: "get", key: "gaze.weights.angle" });
  check(got.result.value === 2.5, "the daemon has gaze.weights.angle = 2.5 (socket get)");
  const nStatus = a.statuses.length;
  a.client.setParameters([{ name: "gaze.weights.angle", value: 500 }], "set2");
  await until(() => a.statuses.length > nStatus, 5000, "an error status for 500");
  const err = a.statuses[a.statuses.length - 1];
  check(err.level === 2 && /out of range/.test(err.message), "an out-of-range value is refused: " + err.message);
  got = await ctl.request({ op: "get", key: "gaze.weights.angle" });
  check(got.result.value === 2.5, "and the daemon keeps 2.5");
  await ctl.request({ op: "set", key: "gaze.weights.angle", value: 1.25 });
  await until(() => a.params.some((p) => !p.id && p.parameters.some((q) => q.name === "gaze.weights.angle" && q.value === 1.25)),
              5000, "a parameter update after a `set` on the socket");
  log("ok a `set` on the socket reaches the parameter subscriber");

  // ---- look-at as a client publish ----
  const jsonCh = a.client.advertise({ topic: "/look_at", encoding: "json", schemaName: "geometry_msgs/msg/PointStamped" });
  const cdrCh = a.client.advertise({ topic: "/clicked_point", encoding: "cdr", schemaName: "geometry_msgs/msg/PointStamped" });
  await sleep(200);
  let n0 = a.statuses.length;
  a.client.sendMessage(jsonCh, Buffer.from(JSON.stringify({ header: { frame_id: "odom" }, point: { x: 2, y: 1, z: 1.5 } })));
  await until(() => a.statuses.length > n0, 5000, "look_at reply");
  check(a.statuses[a.statuses.length - 1].level === 0 && /point_odom_m/.test(a.statuses[a.statuses.length - 1].message),
        "a JSON PointStamped on /look_at is a look_at: " + a.statuses[a.statuses.length - 1].message);
  const msgdefs = path.join(__dirname, "node_modules/@foxglove/rosmsg-msgs-common/msgdefs/ros2humble");
  const psDefs = parse(fs.readFileSync(path.join(msgdefs, "geometry_msgs/msg/PointStamped.msg"), "utf8"), { ros2: true });
  const writer = new MessageWriter(psDefs);
  n0 = a.statuses.length;
  a.client.sendMessage(cdrCh, writer.writeMessage({ header: { stamp: { sec: 0, nanosec: 0 }, frame_id: "base_link" },
                                                     point: { x: 1.5, y: -0.5, z: 1.2 } }));
  await until(() => a.statuses.length > n0, 5000, "look_at reply (CDR)");
  check(a.statuses[a.statuses.length - 1].level === 0, "a CDR PointStamped on /clicked_point (base_link) is a look_at");
  n0 = a.statuses.length;
  a.client.sendMessage(cdrCh, new Uint8Array([0, 1, 0, 0, 9]));
  await until(() => a.statuses.length > n0, 5000, "error for a short CDR message");
  check(a.statuses[a.statuses.length - 1].level === 2, "a short CDR message is an error status: " + a.statuses[a.statuses.length - 1].message);

  // ---- ten clients, one never reading; the tracker's loops ----
  const tracker = async (ms) => {
    const out = { last_us: [] };
    const sample = async () => {
      const s = (await ctl.request({ op: "status" })).result;
      const drops = s.queues.filter((q) => /->tracker/.test(q.name)).reduce((x, q) => x + q.dropped, 0);
      return { loops: s.threads.tracker.loops, last: s.threads.tracker.last_loop_us, drops, t: Date.now() };
    };
    const first = await sample();
    const end = Date.now() + ms;
    let last = first;
    while (Date.now() < end) {
      await sleep(100);
      last = await sample();
      out.last_us.push(last.last);
    }
    // the tracker's loops are bimodal (a wake-up without a scan pair: ~2 us; a merge and
    // tracker update: 0.1-0.3 ms): compare the rate, the median and the 90th percentile
    const sorted = [...out.last_us].sort((x, y) => x - y);
    return {
      rate: ((last.loops - first.loops) * 1000) / (last.t - first.t),
      dropped: last.drops - first.drops,
      median_us: median(out.last_us),
      p90_us: sorted[Math.floor(0.9 * (sorted.length - 1))],
      samples: sorted.length,
    };
  };
  const base = await tracker(4000);
  const fmt = (x) => `${x.rate.toFixed(1)} loops/s, loop time median ${x.median_us.toFixed(0)} us, p90 ${x.p90_us.toFixed(0)} us, ${x.dropped} scans dropped`;
  log("tracker with one client: " + fmt(base));
  const viewers = [];
  for (let i = 0; i < 8; i++) viewers.push(new Viewer(port, "V" + i));
  const silent = rawUpgrade(port);
  let upgraded = false;
  silent.once("data", (d) => {
    upgraded = /^HTTP\/1.1 101/.test(d.toString());
    const subs = [];
    for (let id = 1; id <= 11; id++) subs.push({ id, channelId: id });
    silent.write(clientFrame(1, Buffer.from(JSON.stringify({ op: "subscribe", subscriptions: subs }))));
    silent.pause(); // and never reads again
  });
  await until(() => viewers.every((v) => v.total > 20) && upgraded, 15000, "nine more clients (8 reading + 1 silent) receiving");
  const during = await tracker(6000);
  log("tracker with ten clients: " + fmt(during));
  check(during.rate > 0.9 * base.rate, `tracker rate unchanged (${base.rate.toFixed(1)} -> ${during.rate.toFixed(1)} loops/s)`);
  check(during.p90_us < 2 * base.p90_us + 300,
        `tracker loop time p90 unchanged within 2x + 0.3 ms (${base.p90_us.toFixed(0)} -> ${during.p90_us.toFixed(0)} us)`);
  check(during.dropped === 0, "no scan dropped on the way to the tracker");
  const totals = viewers.map((v) => v.total);
  await sleep(1000);
  check(viewers.every((v, i) => v.total > totals[i]) && viewers.every((v) => v.decodeErrors === 0),
        "every reading client keeps getting messages and decodes them");
  let fox = (await ctl.request({ op: "status" })).result.sinks.find((s) => s.name === "foxglove").state;
  const silentState = fox.per_client.reduce((m, c) => (c.dropped > m.dropped ? c : m), { dropped: 0 });
  check(fox.clients >= 10, `${fox.clients} clients connected`);
  check(silentState.dropped > 0, `the silent client lost ${silentState.dropped} big-channel frames (counted)`);
  // (a paused socket does not see the server's FIN: ask the daemon)
  const tCut = Date.now();
  for (;;) {
    fox = (await ctl.request({ op: "status" })).result.sinks.find((s) => s.name === "foxglove").state;
    if (fox.closed_slow >= 1 || Date.now() - tCut > 60000) break;
    await sleep(250);
  }
  check(fox.closed_slow >= 1 && fox.clients === 9,
        `and it is disconnected once only frames that cannot be dropped are left (closed_slow ${fox.closed_slow}, ` +
        `${((Date.now() - tCut) / 1000).toFixed(1)} s after the check began)`);
  silent.destroy();
  for (const v of viewers) v.client.close();

  // ---- bad input ----
  const closedBad0 = fox.closed_bad_input;
  const garbage = net.connect(port, "127.0.0.1");
  garbage.write(Buffer.from([0x00, 0xff, 0x13, 0x37, 0x0d, 0x0a, 0x0d, 0x0a]));
  check(await closedWithin(garbage, 6000), "bytes that are not HTTP: connection closed");
  const plain = net.connect(port, "127.0.0.1");
  let plainReply = "";
  plain.on("data", (d) => (plainReply += d.toString()));
  plain.write("GET / HTTP/1.1\r\nHost: x\r\n\r\n");
  await closedWithin(plain, 6000);
  check(/^HTTP\/1.1 400/.test(plainReply) && plainReply.includes("foxglove.websocket.v1"), "plain HTTP: 400 naming the protocol");
  const noProto = new WebSocket(`ws://127.0.0.1:${port}`);
  const noProtoErr = await new Promise((r) => {
    noProto.on("error", (e) => r(e.message));
    noProto.on("open", () => r("opened"));
  });
  check(/400/.test(noProtoErr), "a WebSocket without the subprotocol is refused: " + noProtoErr);
  n0 = a.statuses.length;
  a.ws.send("{{{ not json");
  await until(() => a.statuses.length > n0, 5000, "error status for garbage JSON");
  check(a.statuses[a.statuses.length - 1].level === 2 && !a.closed, "garbage JSON: an error status, the connection stays");
  const reserved = rawUpgrade(port);
  reserved.once("data", () => reserved.write(clientFrame(0x3, Buffer.from("xyz"))));
  check(await closedWithin(reserved, 6000), "a frame with a reserved opcode: connection closed");
  const big = new Viewer(port, "big");
  await until(() => big.info, 5000, "big client connected");
  const bigClosed = new Promise((r) => big.ws.on("close", (code) => r(code)));
  big.ws.send("x".repeat(1024 * 1024));
  const code = await Promise.race([bigClosed, sleep(6000).then(() => "open")]);
  // the server sends close 1009 "message too big" and drops the connection; whether the
  // client reads that frame before the reset of the unread rest depends on timing (1006)
  check(code === 1009 || code === 1006, "a 1 MiB message (max_incoming_kib 256): connection closed (code " + code + ")");
  const aTotal = a.total;
  await sleep(500);
  check(a.total > aTotal && !a.closed, "the first client is still served");
  check((await ctl.request({ op: "ping" })).ok, "the daemon is up (ping)");
  fox = (await ctl.request({ op: "status" })).result.sinks.find((s) => s.name === "foxglove").state;
  check(fox.closed_bad_input >= closedBad0 + 2, `status counts the bad connections (closed_bad_input ${fox.closed_bad_input})`);
  check(a.decodeErrors === 0, `client A decoded all ${a.total} messages`);

  a.client.close();
  const d = daemon;
  daemon = null;
  const exit = new Promise((r) => d.on("exit", (c) => r(c)));
  d.kill("SIGTERM");
  const rc = await Promise.race([exit, sleep(5000).then(() => "hung")]);
  if (rc !== 0) {
    d.kill("SIGKILL");
    fail(`attentiond exited ${rc} on SIGTERM: ${stderr.slice(-2000)}`);
  }
  log("ok attentiond stopped cleanly");
  console.log(JSON.stringify({ tracker_one_client: base, tracker_ten_clients: during, messages_a: a.counts }));
  process.exit(0);
}

main().catch((e) => fail(e.stack || String(e)));
