// Times Chromium's compile of the playground's own compute pipelines, one
// at a time (docs/performance.md, "The GPU tile pass on SwiftShader").
// Usage, after `cargo xtask web` and `npm ci` in web/:
//   node web/tests/pipelines.mjs SITE EXAMPLE ENTRY[:CERTIFIED] ...
// e.g. node web/tests/pipelines.mjs target/web ditorus main:0 screen_tiles enclose
// It opens SITE/?example=EXAMPLE on WebGPU (SwiftShader here), captures
// the shader modules the page's worker creates, then compiles each ENTRY
// (with the pipeline constant CERTIFIED when given) from the module the
// page would compile it from, on a fresh device each, with
// `layout: 'auto'`, and prints the seconds, or "over 60 s", or the error. Set IMP4_CHROMIUM for
// another browser than /usr/bin/chromium.
import { chromium } from 'playwright-core';
import { serveSite } from './serve.mjs';

const [siteArg, example, ...entries] = process.argv.slice(2);
if (!siteArg || !example || entries.length === 0) {
  console.error('usage: node pipelines.mjs SITE EXAMPLE ENTRY[:CERTIFIED] ...');
  process.exit(2);
}
const { server, site } = await serveSite(siteArg);
const browser = await chromium.launch({
  executablePath: process.env.IMP4_CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--disable-gpu-sandbox', '--enable-unsafe-webgpu'],
});

// The worker's modules: createShaderModule wrapped as the worker starts,
// before its wasm has loaded and asked for a device.
const page = await browser.newPage();
const modules = new Promise((resolve) =>
  page.on('worker', async (worker) => {
    await worker.evaluate(() => {
      self.capturedModules = [];
      const create = GPUDevice.prototype.createShaderModule;
      GPUDevice.prototype.createShaderModule = function (descriptor) {
        self.capturedModules.push(descriptor.code);
        return create.call(this, descriptor);
      };
    });
    await page.evaluate(() => window.imp4.ready);
    resolve(await worker.evaluate(() => self.capturedModules));
  }),
);
await page.goto(`${site}?example=${encodeURIComponent(example)}`);
const codes = await modules;
await page.close();

for (const spec of entries) {
  const [entry, certified] = spec.split(':');
  // As the page: a sampled `main` from the smallest module with the entry
  // (the one without interval code), a certified one from the whole shader.
  const having = codes
    .filter((c) => new RegExp(`@compute[^{]*fn ${entry}\\(`).test(c))
    .sort((a, b) => a.length - b.length);
  const code = certified === '1' ? having[having.length - 1] : having[0];
  if (!code) {
    console.log(`${spec}: no captured module has this entry point`);
    continue;
  }
  const blank = await browser.newPage();
  await blank.goto(`${site}blank`);
  const result = await blank.evaluate(
    async ({ code, entry, certified }) => {
      const adapter = await navigator.gpu.requestAdapter();
      const device = await adapter.requestDevice({
        requiredLimits: { maxStorageBuffersPerShaderStage: adapter.limits.maxStorageBuffersPerShaderStage },
      });
      const module = device.createShaderModule({ code });
      const start = performance.now();
      const constants = certified === undefined ? {} : { CERTIFIED: Number(certified) };
      const made = device
        .createComputePipelineAsync({ layout: 'auto', compute: { module, entryPoint: entry, constants } })
        .then(() => `${((performance.now() - start) / 1000).toFixed(1)} s`, (e) => `error: ${e}`);
      const late = new Promise((resolve) => setTimeout(() => resolve('over 60 s'), 60000));
      return Promise.race([made, late]);
    },
    { code, entry, certified },
  );
  console.log(`${spec}: ${result}`);
  await blank.close();
}
await browser.close();
server.close();
