#!/usr/bin/env node
// Judges the bytes the DDS layer writes through Cyclone (the idlc types of
// drivers/dds/ros2_types.idl, what the ros2 sink puts on the wire) with
// @foxglove/rosmsg2-serialization, from the real .msg definitions: those of
// @foxglove/rosmsg-msgs-common (Humble) for the standard packages, the vendored
// drivers/dds/msg (people_msgs, hri_msgs, rmw_dds_common) and ros2/attention_msgs for the
// rest. Reads what `npm_dds_fixtures write DIR` wrote (dds_ours.json), writes samples of
// theirs for `npm_dds_fixtures check DIR` (dds_theirs.json).
//   node dds_check.js DIR
// For every sample: its JSON has exactly the .msg's fields (recursively); MessageWriter
// writes the same bytes for the same values (but for Cyclone's XTypes tail padding, see
// below); MessageReader reads Cyclone's bytes back to the values. Every top-level type of
// gen_dds.js is there, and every sequence field is non-empty in some sample of it.
// One line per type on stderr; exit 1 at the first failure.
"use strict";
const fs = require("fs");
const path = require("path");
const assert = require("assert");
const { parse } = require("@foxglove/rosmsg");
const { MessageWriter, MessageReader } = require("@foxglove/rosmsg2-serialization");
const { TOP, SEP, msgFile } = require("./gen_dds.js");

const { script, plain, perturb, hex } = require("./script.js");
const { dir, log, fail } = script("dds_check.js", "node dds_check.js DIR  (after npm_dds_fixtures write DIR)");
const npmDefs = path.join(__dirname, "node_modules/@foxglove/rosmsg-msgs-common/msgdefs/ros2humble");

// The .msg text of a type with its dependencies ("MSG: pkg/Type" sections), as ROS 2 tools
// concatenate them: the package's own file for the npm ones (it already carries them), else
// built from the vendored files (dependencies from wherever they are, builtin_interfaces
// left to the parser's time types).
function fullText(type) {
  const [pkg, , name] = type.split("/");
  const npm = path.join(npmDefs, pkg, "msg", name + ".msg");
  if (fs.existsSync(npm)) return fs.readFileSync(npm, "utf8");
  const section = (p, n) => fs.readFileSync(msgFile("ros2humble", p, n), "utf8").split("\n" + SEP + "\n")[0];
  let text = section(pkg, name);
  const seen = new Set([`${pkg}/${name}`]);
  const queue = [[pkg, name]];
  while (queue.length) {
    const [p, n] = queue.shift();
    for (let line of section(p, n).split("\n")) {
      line = line.replace(/#.*/, "").trim();
      if (!line || /^\S+\s+[A-Za-z_][A-Za-z0-9_]*\s*=/.test(line)) continue;
      const base = line.split(/\s+/)[0].replace(/\[.*$/, "").replace(/<=\d+$/, "");
      if (/^(bool|byte|char|u?int(8|16|32|64)|float(32|64)|w?string)$/.test(base)) continue;
      const parts = base.split("/");
      const dp = parts.length === 1 ? p : parts[0];
      const dn = parts[parts.length - 1];
      if (dp === "builtin_interfaces" || seen.has(`${dp}/${dn}`)) continue;
      seen.add(`${dp}/${dn}`);
      text += `\n${SEP}\nMSG: ${dp}/${dn}\n${section(dp, dn)}`;
      queue.push([dp, dn]);
    }
  }
  return text;
}
const defsCache = new Map();
function definitions(type) {
  if (!defsCache.has(type)) defsCache.set(type, parse(fullText(type), { ros2: true }));
  return defsCache.get(type);
}
const sub = (defs, f) => defs.find((d) => d.name === f.type);

// The JSON has exactly the .msg's fields, the right shapes (fixed arrays their length) and
// records the sequence fields seen non-empty (path -> true).
function shape(defs, def, value, where, nonEmpty) {
  const want = def.definitions.filter((f) => !f.isConstant).map((f) => f.name);
  assert.deepStrictEqual(Object.keys(value), want, `${where}: the fields are not the .msg's`);
  for (const f of def.definitions) {
    if (f.isConstant) continue;
    const v = value[f.name];
    const at = `${where}.${f.name}`;
    const one = (x, w) => {
      if (f.isComplex) shape(defs, sub(defs, f), x, w, nonEmpty);
      else if (f.type === "time" || f.type === "duration") assert.deepStrictEqual(Object.keys(x), ["sec", "nanosec"], w);
      else if (f.type === "string") assert.strictEqual(typeof x, "string", w);
      else if (f.type === "bool") assert.strictEqual(typeof x, "boolean", w);
      else assert.strictEqual(typeof x, "number", w);
    };
    if (f.isArray) {
      assert.ok(Array.isArray(v), `${at}: not an array`);
      if (f.arrayLength !== undefined) assert.strictEqual(v.length, f.arrayLength, `${at}: length`);
      else if (v.length > 0) nonEmpty.add(at.replace(/^[^.]*/, "").replace(/\[\d+\]/g, ""));
      v.forEach((x, i) => one(x, `${at}[${i}]`));
    } else {
      one(v, at);
    }
  }
}
function sequencePaths(defs, def, prefix, out) {
  for (const f of def.definitions) {
    if (f.isConstant) continue;
    const at = `${prefix}.${f.name}`;
    if (f.isArray && f.arrayLength === undefined) out.push(at);
    if (f.isComplex) sequencePaths(defs, sub(defs, f), at, out);
  }
  return out;
}

// JSON value -> what MessageWriter takes (uint8[] as Uint8Array)
function toJs(defs, def, value) {
  const out = {};
  for (const f of def.definitions) {
    if (f.isConstant) continue;
    let v = value[f.name];
    if (f.isComplex) v = f.isArray ? v.map((e) => toJs(defs, sub(defs, f), e)) : toJs(defs, sub(defs, f), v);
    else if (f.isArray && f.type === "uint8") v = Uint8Array.from(v);
    out[f.name] = v;
  }
  return out;
}

// Cyclone follows XTypes 1.3 (7.6.3.1.2): it pads a sample to a multiple of 4 bytes with
// zeros and puts the count of those bytes in the low 2 bits of the encapsulation options;
// rosmsg2-serialization (and rmw_fastrtps, drivers/ros2msg) leave the options 0 and do not
// pad. Readers ignore both. Returns Cyclone's bytes without that tail, or fails.
function withoutXtypesPadding(type, b) {
  if (b.length < 4) fail(`${type}: ${b.length} bytes`);
  if (b[0] !== 0x00 || b[1] !== 0x01) fail(`${type}: encapsulation ${hex(b.subarray(0, 2))}, not CDR_LE (plain CDR, XCDR1)`);
  const pad = b[3] & 3;
  if (b[2] !== 0 || (b[3] & ~3) !== 0) fail(`${type}: encapsulation options ${hex(b.subarray(2, 4))}`);
  if (b.length % 4 !== 0) fail(`${type}: ${b.length} bytes, not padded to a multiple of 4`);
  for (let i = 1; i <= pad; i++) if (b[b.length - i] !== 0) fail(`${type}: padding byte not zero`);
  const out = Buffer.from(b.subarray(0, b.length - pad));
  out[3] = 0;
  return out;
}

function main() {
  const ours = JSON.parse(fs.readFileSync(path.join(dir, "dds_ours.json"), "utf8"));
  const byType = new Map();
  for (const s of ours) {
    if (!byType.has(s.type)) byType.set(s.type, []);
    byType.get(s.type).push(s);
  }
  assert.deepStrictEqual([...byType.keys()].sort(), [...TOP].sort(), "the types of npm_dds_fixtures are not gen_dds.js's TOP");
  const theirs = [];
  for (const [type, samples] of byType) {
    const defs = definitions(type);
    const writer = new MessageWriter(defs);
    const reader = new MessageReader(defs);
    const nonEmpty = new Set();
    let padded = 0;
    for (const s of samples) {
      const where = `${type} (${s.case})`;
      try {
        shape(defs, defs[0], s.value, where, nonEmpty);
      } catch (e) {
        fail(e.message);
      }
      const cyclone = Buffer.from(s.hex, "hex");
      const mine = withoutXtypesPadding(where, cyclone);
      if (mine.length !== cyclone.length) padded++;
      const want = Buffer.from(writer.writeMessage(toJs(defs, defs[0], s.value)));
      if (!mine.equals(want)) fail(`${where}: Cyclone's CDR differs from MessageWriter's\n  cyclone ${s.hex}\n  theirs  ${want.toString("hex")}`);
      const back = plain(reader.readMessage(cyclone));
      try {
        assert.deepStrictEqual(back, s.value);
      } catch (e) {
        fail(`${where}: MessageReader reads Cyclone's bytes as ${JSON.stringify(back)}, the sample was ${JSON.stringify(s.value)}`);
      }
      const other = perturb(defs, defs[0], s.value);
      theirs.push({ type, value: other, hex: hex(writer.writeMessage(toJs(defs, defs[0], other))) });
    }
    const missing = sequencePaths(defs, defs[0], "", []).filter((p) => !nonEmpty.has(p));
    if (missing.length) fail(`${type}: no sample has a non-empty ${missing.join(", ")}`);
    log(`ok: ${type}: ${samples.length} samples (${padded} with Cyclone's tail padding): Cyclone's bytes equal MessageWriter's, MessageReader reads them back`);
  }
  fs.writeFileSync(path.join(dir, "dds_theirs.json"), JSON.stringify(theirs));
  log(`ok: ${ours.length} samples of ${byType.size} types; wrote ${theirs.length} of theirs`);
}
main();
