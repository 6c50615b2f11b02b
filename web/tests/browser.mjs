// The playground in headless Chromium (tests/web.rs runs this and judges
// what it writes). Usage: node browser.mjs JOB.json, where the job names
// the built site, an output folder, the Chromium binary, the examples,
// the pictures to render, a broken scene and its fix, and WGSL modules
// for Tint. Writes OUT/results.json, the PNGs it names, and screenshots.
// It asserts nothing itself: every check is the Rust test's.
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import { chromium } from 'playwright-core';

const job = JSON.parse(fs.readFileSync(process.argv[2], 'utf8'));
const results = { examples: {}, renders: {}, timings: {} };
const out = (name) => path.join(job.out, name);
const savePng = (name, dataUrl) => {
  fs.writeFileSync(out(name), Buffer.from(dataUrl.replace(/^data:image\/png;base64,/, ''), 'base64'));
  return out(name);
};

const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm' };
const server = http.createServer((request, response) => {
  const name = decodeURIComponent(new URL(request.url, 'http://x').pathname).replace(/^\/+/, '') || 'index.html';
  const file = path.join(job.site, name);
  if (!file.startsWith(job.site) || !fs.existsSync(file)) {
    response.writeHead(404).end();
    return;
  }
  response.writeHead(200, { 'Content-Type': TYPES[path.extname(file)] || 'application/octet-stream' });
  response.end(fs.readFileSync(file));
});
await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
const site = `http://127.0.0.1:${server.address().port}/`;

const FLAGS = [
  '--no-sandbox',
  '--disable-gpu-sandbox',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
];

async function launch(webgpu) {
  return chromium.launch({
    executablePath: job.chromium,
    headless: true,
    args: webgpu ? [...FLAGS, '--enable-unsafe-webgpu'] : FLAGS,
  });
}

async function open(context, url) {
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (error) => errors.push(String(error)));
  const start = Date.now();
  await page.goto(url);
  await page.evaluate(() => window.imp4.ready);
  return { page, errors, ms: Date.now() - start };
}

const render = (page, size) => page.evaluate((s) => window.imp4.render(s), size);
const state = (page) => page.evaluate(() => window.imp4.state());
const canvasPixels = (page) =>
  page.evaluate(() => {
    const canvas = document.getElementById('picture');
    return canvas.toDataURL('image/png');
  });

// --- The CPU fallback: no --enable-unsafe-webgpu ------------------------------
{
  const browser = await launch(false);
  const context = await browser.newContext({ viewport: { width: 1400, height: 800 } });

  // Every example through ?example= and through setScene.
  const first = await open(context, `${site}?example=${encodeURIComponent(job.examples[0])}`);
  results.timings.firstPictureMs = first.ms;
  for (const name of job.examples) {
    const { page, errors } = await open(context, `${site}?example=${encodeURIComponent(name)}`);
    const viaQuery = await state(page);
    const text = job.exampleTexts[name];
    const viaSetScene = await page.evaluate((t) => window.imp4.setScene(t), text);
    results.examples[name] = { viaQuery, viaSetScene, errors };
    await page.close();
  }
  await first.page.close();

  // Pictures against imp4c.
  const { page, errors } = await open(context, `${site}?example=tiger`);
  for (const picture of job.compare) {
    const set = await page.evaluate((t) => window.imp4.setScene(t), picture.text);
    const dataUrl = await render(page, { width: picture.width, height: picture.height });
    results.renders[picture.name] = { ok: set.ok, png: savePng(`web-${picture.name.replace(/\//g, "-")}.png`, dataUrl) };
  }

  // A broken scene: diagnostics, the last picture kept; the fix redraws.
  const good = await page.evaluate((t) => window.imp4.setScene(t), job.fixed);
  const before = await canvasPixels(page);
  const broken = await page.evaluate((t) => window.imp4.setScene(t), job.broken);
  const afterBroken = await canvasPixels(page);
  const brokenState = await state(page);
  const fixed = await page.evaluate((t) => window.imp4.setScene(t), job.fixed);
  results.broken = {
    good,
    broken,
    brokenState,
    kept: before === afterBroken,
    fixed,
    fixedState: await state(page),
  };

  // A drag on #picture, on the tiger: previews while it goes on, a new
  // picture after.
  await page.evaluate((t) => window.imp4.setScene(t), job.exampleTexts.tiger);
  const box = await page.locator('#picture').boundingBox();
  const beforeDrag = savePng('drag-before.png', await render(page, { width: 96, height: 72 }));
  const frames = [];
  const dragStart = Date.now();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  for (let i = 1; i <= 10; i++) {
    await page.mouse.move(box.x + box.width / 2 + 8 * i, box.y + box.height / 2 + 3 * i);
    await page.waitForTimeout(50);
    frames.push((await state(page)).frame);
  }
  await page.mouse.up();
  results.timings.dragMs = Date.now() - dragStart;
  await page.waitForTimeout(300);
  await page.waitForFunction(() => window.imp4.state().frame && !window.imp4.state().frame.preview);
  results.drag = {
    frames,
    before: beforeDrag,
    after: savePng('drag-after.png', await render(page, { width: 96, height: 72 })),
    settled: await state(page),
  };

  // The share link opened in a new page draws the same picture.
  const shareUrl = await page.evaluate(() => window.imp4.shareUrl());
  const shared = await open(context, shareUrl);
  results.share = {
    url: shareUrl,
    original: savePng('share-original.png', await render(page, { width: 96, height: 72 })),
    opened: savePng('share-opened.png', await render(shared.page, { width: 96, height: 72 })),
    errors: shared.errors,
  };
  await shared.page.close();

  // A render past the budget stops, says so, and the page goes on.
  const bounded = await open(context, `${site}?example=hypersphere&budget=2`);
  const beforeStop = savePng('budget-before.png', await render(bounded.page, { width: 96, height: 72 }));
  const stopped = await bounded.page.evaluate(() =>
    window.imp4.render({ width: 4096, height: 4096 }).then(() => 'drawn', (error) => String(error.message)),
  );
  results.budget = {
    stopped,
    message: await bounded.page.evaluate(() => document.getElementById('message').textContent),
    after: savePng('budget-after.png', await render(bounded.page, { width: 96, height: 72 })),
    before: beforeStop,
  };
  await bounded.page.close();

  // The self-contained page, from file://, with the network off.
  const html = await page.evaluate(() => window.imp4.standalone());
  const file = out('standalone.html');
  fs.writeFileSync(file, html);
  const offline = await browser.newContext({ offline: true });
  const standalone = await open(offline, `file://${file}`);
  results.standalone = {
    bytes: html.length,
    original: results.share.original,
    opened: savePng('standalone-opened.png', await render(standalone.page, { width: 96, height: 72 })),
    state: await state(standalone.page),
    errors: standalone.errors,
  };
  await offline.close();

  // A look: the page with the tiger.
  await page.evaluate((t) => window.imp4.setScene(t), job.exampleTexts.tiger);
  results.timings.tigerFrameMs = (await state(page)).frameMs;
  await page.screenshot({ path: out('page-cpu.png') });
  results.cpuState = await state(page);
  results.pageErrors = errors;
  await browser.close();
}

// --- Tint: every WGSL module through createShaderModule ----------------------
{
  const browser = await launch(true);
  const page = await browser.newPage();
  // A page of the site only for a secure context, where navigator.gpu is.
  await page.goto(site);
  results.tint = {};
  for (const shader of job.shaders) {
    const code = fs.readFileSync(shader, 'utf8');
    results.tint[shader] = await page.evaluate(async (code) => {
      if (!navigator.gpu) return { skipped: 'no navigator.gpu' };
      const adapter = await navigator.gpu.requestAdapter();
      if (!adapter) return { skipped: 'no adapter' };
      const device = await adapter.requestDevice();
      const module = device.createShaderModule({ code });
      const info = await module.getCompilationInfo();
      return {
        errors: info.messages
          .filter((m) => m.type === 'error')
          .map((m) => `${m.lineNum}:${m.linePos}: ${m.message}`),
      };
    }, code);
  }
  await browser.close();
}

server.close();
fs.writeFileSync(out('results.json'), JSON.stringify(results, null, 1));
