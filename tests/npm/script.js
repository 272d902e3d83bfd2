// The start every fixture-judging script shares: its DIR argument (usage on --help or
// without one, exit 2), one-line progress and a failure that exits 1, on stderr with the
// script's name.
"use strict";
function script(name, usage) {
  const dir = process.argv[2];
  if (!dir || dir === "--help") {
    console.error("usage: " + usage);
    process.exit(dir ? 0 : 2);
  }
  return {
    dir,
    log: (s) => console.error(name + ": " + s),
    fail: (s) => {
      console.error(name + ": FAIL " + s);
      process.exit(1);
    },
  };
}

// MessageReader output -> plain JSON (typed arrays to arrays)
function plain(v) {
  if (ArrayBuffer.isView(v)) return Array.from(v);
  if (Array.isArray(v)) return v.map(plain);
  if (v && typeof v === "object") return Object.fromEntries(Object.entries(v).map(([k, x]) => [k, plain(x)]));
  return v;
}

// Other values of the same type (def, one of the parsed definitions defs), exact in
// float32 and in range: for the reverse checks. sub(defs, field) finds a complex field's
// definition (by default by its type name).
function perturb(defs, def, value, sub = (ds, f) => ds.find((d) => d.name === f.type)) {
  const out = {};
  for (const f of def.definitions) {
    if (f.isConstant) continue;
    const one = (x) => {
      if (f.isComplex) return perturb(defs, sub(defs, f), x, sub);
      switch (f.type) {
        case "time": case "duration": return { sec: x.sec + 3, nanosec: x.nanosec + 3 };  // builtin_interfaces
        case "bool": return !x;
        case "string": return x + "yz";
        case "float32": case "float64": return x * 2 + 0.25;
        case "uint8": case "byte": case "char": return (x + 3) % 256;
        case "int8": return ((x + 3 + 128) % 256) - 128;
        default: return x + 3;  // int16..uint32: the samples are < 200
      }
    };
    let v = value[f.name];
    if (f.isArray) {
      v = v.map(one);
      if (f.arrayLength === undefined && v.length > 0) v.push(v[0]);  // one element more
    } else {
      v = one(v);
    }
    out[f.name] = v;
  }
  return out;
}

const hex = (u8) => Buffer.from(u8.buffer, u8.byteOffset, u8.byteLength).toString("hex");

module.exports = { script, plain, perturb, hex };
