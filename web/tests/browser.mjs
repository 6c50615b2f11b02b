// The playground in headless Chromium (tests/web.rs runs this and judges
// what it writes). Usage: node browser.mjs JOB.json, where the job names
// the built site, an output folder, the Chromium binary, the examples,
// the pictures to render, a broken scene and its fix, and WGSL modules
// for Tint. Writes OUT/results.json, the PNGs it names, and screenshots.
// It asserts nothing itself: every check is the Rust test's.
import fs from 'node:fs';
import path from 'node:path';
import { chromium } from 'playwright-core';
import { serveSite } from './serve.mjs';

const job = JSON.parse(fs.readFileSync(process.argv[2], 'utf8'));
const results = { examples: {}, renders: {}, timings: {} };
const out = (name) => path.join(job.out, name);
const savePng = (name, dataUrl) => {
  fs.writeFileSync(out(name), Buffer.from(dataUrl.replace(/^data:image\/png;base64,/, ''), 'base64'));
  return out(name);
};

const { server, site } = await serveSite(job.site);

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
const setScene = (page, text) => page.evaluate((t) => window.imp4.setScene(t), text);
const canvasPixels = (page) =>
  page.evaluate(() => {
    const canvas = document.getElementById('picture');
    return canvas.toDataURL('image/png');
  });

// Drags on #picture in ten steps, recording imp4.state().frame after each:
// the previews drawn meanwhile, then the settled full frame.
async function dragPicture(page) {
  const box = await page.locator('#picture').boundingBox();
  const frames = [];
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  for (let i = 1; i <= 10; i++) {
    await page.mouse.move(box.x + box.width / 2 + 8 * i, box.y + box.height / 2 + 3 * i);
    await page.waitForTimeout(50);
    frames.push((await state(page)).frame);
  }
  await page.mouse.up();
  await page.waitForTimeout(300);
  await page.waitForFunction(() => window.imp4.state().frame && !window.imp4.state().frame.preview);
  return frames;
}

// The load time to the first picture, on the hypersphere.
async function firstPicture(context) {
  const { page, ms } = await open(context, `${site}?example=hypersphere`);
  const seen = await state(page);
  await page.close();
  return { ms, frameMs: seen.frameMs, backend: seen.backend };
}

// A render past the budget (`?budget=SECONDS`) stops the worker; a fresh
// one goes on with the last good scene, on the same backend. The budget
// holds the scene's first check and draw (on WebGPU, its shader's
// compile too), not a picture of 4096 x 4096.
async function pastBudget(context, prefix, budget) {
  const bounded = await open(context, `${site}?example=hypersphere&budget=${budget}`);
  const before = savePng(`${prefix}budget-before.png`, await render(bounded.page, { width: 96, height: 72 }));
  const stateBefore = await state(bounded.page);
  const stopped = await bounded.page.evaluate(() =>
    window.imp4.render({ width: 4096, height: 4096 }).then(() => 'drawn', (error) => String(error.message)),
  );
  const seen = {
    stopped,
    message: await bounded.page.evaluate(() => document.getElementById('message').textContent),
    after: savePng(`${prefix}budget-after.png`, await render(bounded.page, { width: 96, height: 72 })),
    before,
    stateBefore,
    stateAfter: await state(bounded.page),
    errors: bounded.errors,
  };
  await bounded.page.close();
  return seen;
}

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
  const beforeDrag = savePng('drag-before.png', await render(page, { width: 96, height: 72 }));
  const frames = await dragPicture(page);
  results.timings.cpuDragFrames = frames;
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
  results.budget = await pastBudget(context, '', 2);
  results.timings.cpuFirstPicture = await firstPicture(context);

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
  results.timings.cpuTigerFrameMs = (await state(page)).frameMs;
  await page.screenshot({ path: out('page-cpu.png') });
  results.cpuState = await state(page);
  results.pageErrors = errors;
  await browser.close();
}

// --- WebGPU on SwiftShader: --enable-unsafe-webgpu ----------------------------
{
  const browser = await launch(true);
  const context = await browser.newContext({ viewport: { width: 1400, height: 800 } });
  const gpu = (results.gpu = { examples: {}, renders: {} });

  // Every example through ?example=, each in its own page...
  for (const name of job.examples) {
    const { page, errors } = await open(context, `${site}?example=${encodeURIComponent(name)}`);
    gpu.examples[name] = { viaQuery: await state(page), errors };
    await page.close();
  }
  // ...and through setScene, one after another in one page, which also
  // hands the device from scene to scene.
  const { page, errors } = await open(context, `${site}?example=tiger`);
  for (const name of job.examples) {
    const viaSetScene = await setScene(page, job.exampleTexts[name]);
    gpu.examples[name].viaSetScene = viaSetScene;
    gpu.examples[name].afterSetScene = await state(page);
  }

  // Pictures against imp4c.
  for (const picture of job.compare) {
    const set = await setScene(page, picture.text);
    const dataUrl = await render(page, { width: picture.width, height: picture.height });
    gpu.renders[picture.name] = {
      ok: set.ok,
      png: savePng(`gpu-${picture.name.replace(/\//g, '-')}.png`, dataUrl),
      state: await state(page),
    };
  }

  // "compiling shader" shows while the pipeline compiles.
  gpu.compiling = await page.evaluate(async (text) => {
    const status = document.getElementById('status');
    const seen = [];
    const observer = new MutationObserver(() => seen.push(status.textContent));
    observer.observe(status, { childList: true, characterData: true, subtree: true });
    let flagged = false;
    const timer = setInterval(() => {
      flagged = flagged || window.imp4.state().compiling;
    }, 5);
    const set = await window.imp4.setScene(text);
    clearInterval(timer);
    observer.disconnect();
    return { ok: set.ok, seen, flagged, after: window.imp4.state().compiling };
  }, job.exampleTexts.hypersphere);

  // A drag: previews on the GPU.
  await setScene(page, job.exampleTexts.tiger);
  results.timings.gpuTigerFrameMs = (await state(page)).frameMs;
  const before = savePng('gpu-drag-before.png', await render(page, { width: 96, height: 72 }));
  const frames = await dragPicture(page);
  results.timings.gpuDragFrames = frames;
  gpu.drag = {
    frames,
    before,
    after: savePng('gpu-drag-after.png', await render(page, { width: 96, height: 72 })),
    settled: await state(page),
  };
  await setScene(page, job.exampleTexts.tiger);
  await page.screenshot({ path: out('page-gpu.png') });

  // A lost device: the picture goes on, and a new device draws.
  const hypersphere = job.compare.find((p) => p.name === 'hypersphere');
  await setScene(page, hypersphere.text);
  const size = { width: hypersphere.width, height: hypersphere.height };
  await page.evaluate(() => window.imp4.testing.loseDevice());
  const lostPng = savePng('gpu-lost.png', await render(page, size));
  const lostState = await state(page);
  const recoveredPng = savePng('gpu-recovered.png', await render(page, size));
  gpu.lost = { lost: lostPng, lostState, recovered: recoveredPng, recoveredState: await state(page) };

  // Trees past a storage buffer's limit (capped at 64 KiB) draw shallower.
  const capped = await open(context, `${site}?example=hypersphere&max-buffer=65536`);
  gpu.capped = {
    state: await state(capped.page),
    png: savePng('gpu-capped.png', await render(capped.page, size)),
    errors: capped.errors,
  };
  await capped.page.close();

  gpu.budget = await pastBudget(context, 'gpu-', 10);
  results.timings.gpuFirstPicture = await firstPicture(context);
  gpu.errors = errors;
  await context.close();

  // --- Tint: every WGSL module through createShaderModule --------------------
  // A page of the site only for a secure context, where navigator.gpu is.
  const tint = await browser.newPage();
  await tint.goto(site);
  results.tint = {};
  for (const shader of job.shaders) {
    const code = fs.readFileSync(shader, 'utf8');
    results.tint[shader] = await tint.evaluate(async (code) => {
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
