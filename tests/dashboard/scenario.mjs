// Runs one browser scenario of the dashboard: `node scenario.mjs NAME` (scenarios/NAME.mjs).
// Started by dashboard_browser_test.cpp with the daemon's URL, the tokens, the examples,
// playwright-core's folder, Chromium and the artifacts folder in the environment.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { runScenario } from './scenarios/lib.mjs';

const name = process.argv[2];
const dir = path.join(path.dirname(fileURLToPath(import.meta.url)), 'scenarios');
const file = path.join(dir, `${name}.mjs`);
if (!name || !fs.existsSync(file) || name === 'lib') {
  const known = fs.readdirSync(dir).filter((f) => f.endsWith('.mjs') && f !== 'lib.mjs').map((f) => f.slice(0, -4));
  console.error(`usage: node scenario.mjs NAME, NAME one of ${known.join(', ')}`);
  process.exit(2);
}
// Which Node.js and playwright-core run it; the tests on Debian's Node.js ask for its major
// version (SPRINGTUNE_EXPECT_NODE_MAJOR) and fail on any other.
let playwrightVersion = 'not found';
try {
  const manifest = path.join(process.env.PLAYWRIGHT_PATH ?? '', 'playwright-core', 'package.json');
  playwrightVersion = JSON.parse(fs.readFileSync(manifest, 'utf8')).version;
} catch {
  // loadPlaywright() says what is missing
}
console.log(`node ${process.version} (${process.execPath}), playwright-core ${playwrightVersion}`);
const major = process.env.SPRINGTUNE_EXPECT_NODE_MAJOR;
if (major && process.versions.node.split('.')[0] !== major) {
  console.error(`this run is for Node.js ${major}, not ${process.version} (${process.execPath})`);
  process.exit(1);
}
const { default: scenario } = await import(pathToFileURL(file).href);
process.exit(await runScenario(name, scenario));
