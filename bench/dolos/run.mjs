// Dolos (@dodona/dolos-lib, pinned in package.json) on a class laid out by tools/similarity_vs_dolos.py:
//   node run.mjs LAYOUT OUT.json NOTEBOOK...
// LAYOUT/<notebook>/<student>.py is a student's notebook as one Python file, LAYOUT/<notebook>.template.py
// the released notebook's code (Dolos's template: what everyone was given is not counted). Default options,
// one Dolos per notebook. Writes {notebook: [[a, b, similarity], ...]} for every pair of files.
import { Dolos } from "@dodona/dolos-lib";
import { readdirSync, writeFileSync } from "node:fs";
import { join, basename } from "node:path";

const [layout, out, ...notebooks] = process.argv.slice(2);
const found = {};
for (const notebook of notebooks) {
  const folder = join(layout, notebook);
  const files = readdirSync(folder).filter(f => f.endsWith(".py")).sort().map(f => join(folder, f));
  const dolos = new Dolos({ language: "python" });
  const report = await dolos.analyzePaths(files, join(layout, `${notebook}.template.py`));
  found[notebook] = report.allPairs().map(p => [
    basename(p.leftFile.path, ".py"), basename(p.rightFile.path, ".py"), p.similarity]);
}
writeFileSync(out, JSON.stringify(found));
