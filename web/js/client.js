// The page's side of the worker (worker.js): calls that resolve with the
// worker's answer, each bounded by a budget. A call past its budget, or
// a trap in the wasm, stops the worker and starts a fresh one, which is
// given the last good scene again, so the tab never hangs and the page
// goes on ("stopped after N s").
import workerSource from './worker.bundle.txt';

// What a check and a full picture may take before the worker is stopped.
export const BUDGET_SECONDS = 60;

export class Stopped extends Error {}

export class Client {
  constructor(wasm) {
    this.wasm = wasm;
    this.url = URL.createObjectURL(new Blob([workerSource], { type: 'text/javascript' }));
    this.next = 1;
    this.pending = new Map();
    this.lastScene = null;
    this.examples = [];
  }

  // Starts the worker and gives it the wasm; resolves with the examples.
  async start() {
    this.worker = new Worker(this.url);
    this.worker.onmessage = (event) => this.answer(event.data);
    this.worker.onerror = (event) => this.failAll(`the worker failed: ${event.message}`);
    const { examples } = await this.call('init', { wasm: this.wasm.slice(0) });
    this.examples = examples;
    if (this.lastScene !== null) {
      await this.call('setScene', { text: this.lastScene, keepView: false });
    }
    return examples;
  }

  call(op, args = {}, budget = BUDGET_SECONDS) {
    const id = this.next++;
    return new Promise((resolve, reject) => {
      const timer = setTimeout(() => this.stop(id, budget), budget * 1000);
      this.pending.set(id, { resolve, reject, timer, op, args });
      this.worker.postMessage({ id, op, args });
    });
  }

  answer({ id, result, error, trap }) {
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
    this.restarting = this.start();
  }

  failAll(message) {
    for (const [, call] of this.pending) {
      clearTimeout(call.timer);
      call.reject(new Stopped(message));
    }
    this.pending.clear();
  }
}
