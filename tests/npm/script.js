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
module.exports = { script };
