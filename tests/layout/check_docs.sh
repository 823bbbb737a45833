#!/usr/bin/env bash
# check_docs.sh FOAMD FOAMCTL -- the documentation names only flags and commands the binaries
# have, so a renamed or removed one cannot linger in README.md or docs/*.md.
#
# Read outside fenced blocks: every inline code span that starts with a flag (`--name ...`)
# must name a flag of `foamd --help`, `foamctl --help` or `foamctl help COMMAND`, and every
# span that starts with `foamctl WORD` must name one of foamctl's commands. A span about
# another program's flag names that program first (`cmake --target fuzz_http`). Prints each
# miss with its file and line, and exits 1 if there is one.
set -euo pipefail
foamd=$1 foamctl=$2
cd "$(dirname "$0")/../.."
commands=$("$foamctl" --help | awk '/^Commands:/ { on = 1; next } on && /^  [a-z]/ { print $1 }')
[ -n "$commands" ] || { echo "check_docs: no commands in foamctl --help"; exit 1; }
helps=$({ "$foamd" --help; "$foamctl" --help; for c in $commands; do [ "$c" = help ] || "$foamctl" help "$c"; done; } 2>&1)
FLAGS=$(grep -o -- '--[a-z][a-z0-9-]*' <<<"$helps" | sort -u) COMMANDS=$commands \
  node - README.md docs/*.md <<'JS'
const fs = require("fs");
const flags = new Set(process.env.FLAGS.split(/\s+/));
const commands = new Set([...process.env.COMMANDS.split(/\s+/), "help"]);
const files = process.argv.slice(2);
let bad = 0;
for (const path of files) {
  let fenced = false;
  fs.readFileSync(path, "utf8").split("\n").forEach((line, i) => {
    if (line.startsWith("```")) { fenced = !fenced; return; }
    if (fenced) return;
    for (const [, span] of line.matchAll(/`([^`]+)`/g)) {
      const flag = span.match(/^(--[a-z][a-z0-9-]*)/);
      if (flag && !flags.has(flag[1])) {
        console.log(`${path}:${i + 1}: ${flag[1]} is no flag of foamd or foamctl ` +
                    "(another program's? name it first in the span)");
        bad++;
      }
      const cmd = span.match(/^foamctl ([a-z][a-z-]*)/);
      if (cmd && !commands.has(cmd[1])) {
        console.log(`${path}:${i + 1}: foamctl has no command '${cmd[1]}'`);
        bad++;
      }
    }
  });
}
console.log(`check_docs: ${files.length} files read, ${bad} names missing from the binaries`);
process.exit(bad ? 1 : 0);
JS
