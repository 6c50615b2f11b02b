// The page's side of the worker (worker.js): calls that resolve with the
// worker's answer, each bounded by a budget. A call past its budget, or
// a trap in the wasm, stops the worker and starts a fresh one, which is
// given the last good scene again, so the tab never hangs and the page
// goes on ("stopped after N s").
import workerSource from './worker.bundle.txt';

// What a check and a full picture may take before the worker is stopped,
// unless the page's address says `?budget=SECONDS` (1 to 600).
export const DEFAULT_BUDGET_SECONDS = 60;

export class Stopped extends Error {}

export class Client {
  // `options.bufferCap` caps the GPU's storage buffers (tests);
  // `options.onProgress(what)` hears a call's progress ("compiling shader").
  constructor(wasm, budget, options = {}) {
    this.wasm = wasm;
    this.budget = budget;
    this.options = options;
    this.url = URL.createObjectURL(new Blob([workerSource], { type: 'text/javascript' }));
    this.next = 1;
    this.pending = new Map();
    this.lastScene = null;
    this.examples = [];
  }

  // Starts the worker, gives it the wasm and opens the GPU there;
  // resolves with { examples, maxSceneBytes, gpu } (gpu: { backend,
  // adapter } or { backend: 'cpu', reason }).
  async start() {
    this.worker = new Worker(this.url);
    this.worker.onmessage = (event) => this.answer(event.data);
    this.worker.onerror = (event) => this.failAll(`the worker failed: ${event.message}`);
    // Starting, and drawing again the scene that drew before (on the GPU,
    // compiling its shader again), may take longer than a short budget
    // allows: at least the default one, or a slow machine would restart
    // for ever.
    const budget = Math.max(this.budget, DEFAULT_BUDGET_SECONDS);
    const args = { wasm: this.wasm.slice(0), bufferCap: this.options.bufferCap };
    const started = await this.post('init', args, budget);
    this.examples = started.examples;
    this.started = started;
    if (this.lastScene !== null) {
      await this.post('setScene', { text: this.lastScene, keepView: false }, budget);
    }
    return started;
  }

  // A call, after the restart under way, if any.
  async call(op, args = {}) {
    if (this.restarting) await this.restarting.catch(() => {});
    return this.post(op, args);
  }

  post(op, args, budget = this.budget) {
    const id = this.next++;
    return new Promise((resolve, reject) => {
      const timer = setTimeout(() => this.stop(id, budget), budget * 1000);
      this.pending.set(id, { resolve, reject, timer, op, args });
      this.worker.postMessage({ id, op, args });
    });
  }

  answer({ id, result, error, trap, progress }) {
    if (progress !== undefined) {
      if (this.options.onProgress) this.options.onProgress(progress);
      return;
    }
    const call = this.pending.get(id);
    if (!call) return;
    this.pending.delete(id);
    clearTimeout(call.timer);
    if (error === undefined) {
      if (call.op === 'setScene' && result.ok) this.lastScene = call.args.text;
      call.resolve(result);
    } else if (trap) {
      this.restart(`internal error in the wasm: ${error}`);
      call.reject(new Error(`internal error in the wasm: ${error}`));
    } else {
      call.reject(new Error(error));
    }
  }

  // The call `id` outlived `budget` seconds: every call in flight fails.
  stop(id, budget) {
    if (!this.pending.has(id)) return;
    this.restart(`stopped after ${budget} s`);
  }

  restart(message) {
    this.worker.terminate();
    this.failAll(message);
    this.restarting = this.start().finally(() => {
      this.restarting = null;
    });
  }

  failAll(message) {
    for (const [, call] of this.pending) {
      clearTimeout(call.timer);
      call.reject(new Stopped(message));
    }
    this.pending.clear();
  }
}
