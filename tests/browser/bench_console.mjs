// Benchmark (not a test): the console's JavaScript work per frame. Starts a
// real leadtime-server with the office map (it serves web/dist and the scene
// at GET /api/world), opens web/dist/bench.html in headless Chromium, and
// prints the page's JSON line: median and p99 over 2000 frames of parsing a
// state frame, the state update and the scene update (interpolation, robot,
// ghost, command arrow, trail, floor, camera), not the render.
//
//   cd tests && node browser/bench_console.mjs [--frames 2000] [--render-every 4] [--no-world] [--catching]
//
// --catching runs the catching room (shared/data/maps/catching.map) instead, every frame
// with a synthetic catching block: the arm, the ball and a 40-sample
// trajectory with its uncertainty funnel to update as well.
//
// The page is served cross-origin isolated (COOP/COEP added by the browser's
// request routing, since the server does not send them), which gives
// performance.now() 5 µs resolution instead of 100 µs. Drawing every 4th
// frame keeps the renderer's work in the loop without waiting for software
// WebGL on every frame; drawing is not in the timed part either way.
//
// Target (issue 5): median ≤ 4 ms, p99 ≤ 10 ms with the office map.

import fs from 'node:fs';
import path from 'node:path';
import { launchBrowser, webRoot } from '../lib/console_page.mjs';
import { repoRoot, startServer } from '../lib/stack.mjs';

const args = process.argv.slice(2);
const option = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : fallback;
};
const frames = Number(option('--frames', '2000'));
const renderEvery = Number(option('--render-every', '4'));
const world = !args.includes('--no-world');
const catching = args.includes('--catching');
const TARGET = { median_ms: 4, p99_ms: 10 };

if (!fs.existsSync(path.join(webRoot, 'bench.html'))) {
  console.error(`${webRoot}/bench.html missing: run "npx vite build" in web/`);
  process.exit(2);
}

const server = await startServer({ args: ['--open-practice', '--map', path.join(repoRoot, 'shared', 'data', 'maps', catching ? 'catching.map' : 'office.map')] });
const browser = await launchBrowser();
let code = 0;
try {
  const page = await browser.newPage({ viewport: { width: 960, height: 540 } });
  const errors = [];
  page.on('pageerror', (err) => errors.push(err.message));
  page.on('console', (msg) => { if (msg.type() === 'error') errors.push(msg.text()); });
  await page.route('**/*', async (route) => {
    const response = await route.fetch();
    await route.fulfill({
      response,
      headers: { ...response.headers(), 'cross-origin-opener-policy': 'same-origin', 'cross-origin-embedder-policy': 'require-corp' },
    });
  });
  const query = `frames=${frames}&render=${renderEvery}&world=${world ? 1 : 0}&catching=${catching ? 1 : 0}`;
  await page.goto(`${server.baseUrl}/bench.html?${query}`, { waitUntil: 'load' });
  await page.waitForFunction(() => window.benchResult !== undefined, null, { timeout: 600000, polling: 500 });
  const result = await page.evaluate(() => window.benchResult);
  if (result.error || errors.length) {
    console.error(`bench failed: ${result.error ?? ''} ${errors.join('; ')}`);
    code = 1;
  } else {
    result.target = TARGET;
    result.within_target = result.median_ms <= TARGET.median_ms && result.p99_ms <= TARGET.p99_ms;
    console.log(JSON.stringify(result));
  }
} finally {
  await browser.close();
  await server.server.stop();
}
process.exit(code);
