// The page's worker: it holds the wasm playground (web/src/lib.rs) and
// answers the page's calls one at a time, in order (a queue: the GPU's
// calls await the browser), so that a long check or render never blocks
// the tab; the page stops the worker when a call outlives its budget
// (client.js). Messages: { id, op, args } in; { id, result } or
// { id, error, trap } out, `trap` when the wasm itself failed (its state is
// then lost and the page starts a new worker), and { progress } while a
// call goes on ("compiling shader", then null).
//
// The GPU lives here too: WebGPU is in workers (WorkerNavigator.gpu), so
// the wasm draws into a storage buffer, reads it back and posts the
// pixels, as on the CPU, and the page paints them (docs/web.md says why).
import init, { Page, examples, maxSceneBytes } from './imp4_web.js';

let page = null;

// Why the page draws on the CPU, or the GPU's adapter.
async function openGpu(bufferCap) {
  if (!self.navigator.gpu) return { backend: 'cpu', reason: 'no WebGPU in this browser' };
  try {
    const name = await page.openGpu(bufferCap || 0);
    return { backend: 'gpu', adapter: name || (await adapterWords()) };
  } catch (reason) {
    return { backend: 'cpu', reason: String(reason) };
  }
}

// The adapter as the browser describes it, where wgpu's name (the
// description) is empty, as Chromium leaves it: "google swiftshader".
async function adapterWords() {
  const adapter = await self.navigator.gpu.requestAdapter();
  const info = (adapter && adapter.info) || {};
  return [info.vendor, info.architecture, info.device].filter(Boolean).join(' ') || 'WebGPU';
}

const ops = {
  async init({ wasm, bufferCap }) {
    await init({ module_or_path: wasm });
    page = new Page();
    return {
      examples: JSON.parse(examples()),
      maxSceneBytes: maxSceneBytes(),
      gpu: await openGpu(bufferCap),
    };
  },
  async setScene({ text, keepView }) {
    const checked = JSON.parse(page.setScene(text, keepView));
    if (checked.ok && page.wantsGpu()) {
      self.postMessage({ progress: 'compiling shader' });
      await page.compileGpu();
      self.postMessage({ progress: null });
    }
    return checked;
  },
  async render({ width, height }) {
    const start = performance.now();
    const rgba = await page.renderRgba(width, height);
    const ms = performance.now() - start;
    return { rgba, width, height, ms, status: JSON.parse(page.status()) };
  },
  png: ({ width, height }) => page.renderPng(width, height),
  drag: ({ kind, dx, dy }) => page.drag(kind, dx, dy),
  wheel: ({ notches }) => page.wheel(notches),
  hyperplane: ({ steps }) => page.hyperplane(steps),
  reset: () => page.reset(),
  toggleView: () => page.toggleView(),
  set: ({ name, value }) =>
    typeof value === 'number' ? page.setNumber(name, value) : page.setWord(name, String(value)),
  status: () => JSON.parse(page.status()),
  savedScene: () => page.savedScene(),
  loseDevice: () => page.loseDevice(),
};

async function answer({ id, op, args }) {
  try {
    const result = await ops[op](args || {});
    const transfer = result && result.rgba ? [result.rgba.buffer] : [];
    self.postMessage({ id, result }, transfer);
  } catch (error) {
    const trap = error instanceof WebAssembly.RuntimeError || error instanceof RangeError;
    const message = typeof error === 'string' ? error : String((error && error.message) || error);
    self.postMessage({ id, error: message, trap });
  }
}

let queue = Promise.resolve();
self.onmessage = (event) => {
  queue = queue.then(() => answer(event.data));
};
