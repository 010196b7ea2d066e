// The browser half of crates/armdyn-cli/tests/browser.rs: opens viewer pages from disk in headless
// Chromium (Debian's /usr/bin/chromium, driven by playwright-core; no browser is downloaded),
// uses them as a person would (clicks on the time slider, on a plot, on play and pause), reads
// back what the page shows through its window.armdyn interface, takes a screenshot, and prints
// one JSON object with what it saw. The Rust test compares that with the library.
//
//   node drive.js JOB.json     JOB: {"chromium": PATH, "pages": [{"path", "screenshot",
//                              "slider": [fractions], "plot_clicks": [[series, fraction]],
//                              "play_ms": N}]}
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const { chromium } = require('playwright-core');

const FLAGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];

async function visit(context, job) {
  const page = await context.newPage();
  const out = { path: job.path, console_errors: [], page_errors: [], requests: [] };
  page.on('console', (m) => {
    if (m.type() === 'error') out.console_errors.push(m.text());
  });
  page.on('pageerror', (e) => out.page_errors.push(String(e)));
  // the page must need nothing but itself
  page.on('request', (r) => {
    if (r.url() !== 'file://' + job.path) out.requests.push(r.url());
  });
  await page.goto('file://' + job.path);
  out.ready = await page
    .waitForFunction(() => window.armdyn && window.armdyn.ready, null, { timeout: 20000 })
    .then(() => true)
    .catch(() => false);
  if (!out.ready) {
    out.api_errors = await page.evaluate(() => (window.armdyn ? window.armdyn.errors : ['no window.armdyn']));
    await page.close();
    return out;
  }
  Object.assign(
    out,
    await page.evaluate(() => ({
      api_errors: armdyn.errors,
      drawn_bodies: armdyn.drawnBodies(),
      frame_count: armdyn.frameCount,
      times: armdyn.times,
      end_effector_frame: armdyn.endEffectorFrame,
      series: armdyn.series,
      meshes: armdyn.meshShapes(),
      renders: armdyn.renders(),
    })),
  );
  const state = () => page.evaluate(() => ({ frame: armdyn.frame(), t: armdyn.time(), tip: armdyn.endEffector(), playing: armdyn.playing() }));
  // the time slider: a click at a fraction of its width
  out.slider = [];
  const slider = await page.locator('#time').boundingBox();
  for (const f of job.slider || []) {
    await page.mouse.click(slider.x + f * slider.width, slider.y + slider.height / 2);
    out.slider.push({ fraction: f, ...(await state()) });
  }
  // a click on a plot moves the time
  out.plot_clicks = [];
  for (const [series, f] of job.plot_clicks || []) {
    const canvas = page.locator(`#plots canvas[data-series="${series}"]`);
    const box = await canvas.boundingBox();
    const plotBox = await page.evaluate(() => armdyn.plotBox());
    const x = plotBox.x + f * plotBox.w;
    await canvas.click({ position: { x, y: box.height / 2 } });
    out.plot_clicks.push({ series, fraction: f, ...(await state()) });
  }
  // play, then pause
  if (job.play_ms) {
    await page.evaluate(() => armdyn.setFrame(0));
    await page.locator('#play').click();
    await page.waitForTimeout(job.play_ms);
    const during = await state();
    await page.locator('#play').click();
    const paused = await state();
    await page.waitForTimeout(200);
    out.play = { during, paused, after: await state() };
    await page.evaluate(() => armdyn.setFrame(Math.round(armdyn.frameCount * 0.4)));
  }
  await page.waitForTimeout(150);
  out.final = await state();
  if (job.screenshot) await page.screenshot({ path: job.screenshot });
  await page.close();
  return out;
}

(async () => {
  const job = JSON.parse(fs.readFileSync(process.argv[2], 'utf8'));
  // a fresh, empty profile for every run
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'armdyn-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: job.chromium,
    args: FLAGS,
    viewport: { width: 1280, height: 760 },
    deviceScaleFactor: 1,
  });
  const pages = [];
  try {
    for (const p of job.pages) pages.push(await visit(context, p));
  } finally {
    await context.close();
    fs.rmSync(profile, { recursive: true, force: true });
  }
  process.stdout.write(JSON.stringify({ pages }) + '\n');
})().catch((e) => {
  process.stderr.write(`drive.js: ${e.stack || e}\n`);
  process.exit(1);
});
