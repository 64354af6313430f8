// Copies the front-end dependencies the page loads from node_modules (installed by `npm ci`
// from package-lock.json) into assets/vendor/, which the server embeds in its binary.
// `--check` only compares them and fails if the committed copies differ (run by
// tests/browser/run.sh, so a changed lock without `npm run vendor` is caught).
import { readFileSync, writeFileSync, mkdirSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const out = join(here, "assets", "vendor");
const files = [
  ["uplot/dist/uPlot.iife.min.js", "uPlot.iife.min.js"],
  ["uplot/dist/uPlot.min.css", "uPlot.min.css"],
  ["uplot/LICENSE", "uPlot.LICENSE"],
];
const check = process.argv.includes("--check");
let stale = 0;
mkdirSync(out, { recursive: true });
for (const [from, to] of files) {
  const src = readFileSync(join(here, "node_modules", from));
  const dst = join(out, to);
  if (check) {
    let cur = null;
    try { cur = readFileSync(dst); } catch { /* missing */ }
    if (!cur || !cur.equals(src)) {
      console.error(`assets/vendor/${to} differs from node_modules/${from}: run \`npm run vendor\``);
      stale++;
    }
  } else {
    writeFileSync(dst, src);
    console.log(`wrote assets/vendor/${to} (${src.length} bytes)`);
  }
}
process.exit(stale ? 1 : 0);
