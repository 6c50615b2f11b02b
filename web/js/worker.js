// The page's worker: it holds the wasm playground (web/src/lib.rs) and
// answers the page's calls one at a time, so that a long check or render
// never blocks the tab; the page stops the worker when a call outlives
// its budget (page.js). Messages: { id, op, args } in; { id, result } or
// { id, error, trap } out, `trap` when the wasm itself failed (its state is
// then lost and the page starts a new worker).
import init, { Page, examples } from './imp4_web.js';

let page = null;

const ops = {
  async init({ wasm }) {
    await init({ module_or_path: wasm });
    page = new Page();
    return { examples: JSON.parse(examples()) };
  },
  setScene: ({ text, keepView }) => JSON.parse(page.setScene(text, keepView)),
  render({ width, height }) {
    const start = performance.now();
    const rgba = page.renderRgba(width, height);
    return { rgba, width, height, ms: performance.now() - start };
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
};

self.onmessage = async (event) => {
  const { id, op, args } = event.data;
  try {
    const result = await ops[op](args || {});
    const transfer = result && result.rgba ? [result.rgba.buffer] : [];
    self.postMessage({ id, result }, transfer);
  } catch (error) {
    const trap = error instanceof WebAssembly.RuntimeError || error instanceof RangeError;
    const message = typeof error === 'string' ? error : String((error && error.message) || error);
    self.postMessage({ id, error: message, trap });
  }
};
