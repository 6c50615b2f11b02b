// The playground page (docs/web.md): the editor, live checking, the
// picture on canvas #picture with the viewer's controls, the examples,
// share links, downloads, and the embedding API `window.imp4`. All the
// work is the wasm's, in a worker (client.js); this file only wires it.
import css from './page.css';
import { Client, Stopped, DEFAULT_BUDGET_SECONDS } from './client.js';
import { makeEditor, setText, markDiagnostics } from './editor.js';
import { encodeScene, decodeScene, linked, MAX_LINK_CHARS } from './share.js';

const SCENE_FILE = 'scene.imp4';
// A pause in typing this long checks the text.
const CHECK_PAUSE_MS = 300;
// Input quiet this long draws the full picture (the viewer's SETTLE).
const SETTLE_MS = 150;
// The viewer's rule for a wheel event's notches (src/view/controls.rs).
const POINTS_PER_NOTCH = 50;
const NOTCHES_PER_PAGE = 4;
const DEFAULT_EXAMPLE = 'tiger';

const el = (tag, props = {}, ...children) => {
  const node = Object.assign(document.createElement(tag), props);
  node.append(...children);
  return node;
};

// What the page knows between calls.
const shown = {
  ok: false,
  view: 'slice',
  backend: 'cpu',
  adapter: null,
  // The backend as the status line names it, and whether a shader compiles.
  label: '',
  compiling: false,
  frameMs: null,
  width: 0,
  height: 0,
  params: [],
  frame: null,
  share: null,
  sceneText: null,
};

let client;
let editor;
let ui;

function layout() {
  document.head.append(el('style', { textContent: css }));
  document.title = 'imp4 playground';
  const examples = el('select', { id: 'examples', title: 'Examples' });
  const button = (id, text, onclick) => el('button', { id, textContent: text, onclick });
  ui = {
    examples,
    diagnostics: el('pre', { id: 'diagnostics' }),
    canvas: el('canvas', { id: 'picture', tabIndex: 0, width: 16, height: 16 }),
    status: el('div', { id: 'status' }),
    note: el('div', { id: 'note' }),
    message: el('div', { id: 'message' }),
    params: el('div', { id: 'params' }),
    editorPane: el('div', { id: 'editor' }),
  };
  const bar = el(
    'header',
    {},
    el('strong', { textContent: 'imp4' }),
    examples,
    button('view', 'Slice / volume', () => act('toggleView')),
    button('share', 'Share', share),
    button('save-png', 'Save PNG', savePng),
    button('save-scene', 'Download .imp4', saveScene),
    button('save-page', 'Download page', savePage),
  );
  const left = el('section', { id: 'left' }, ui.editorPane, ui.diagnostics);
  const right = el('section', { id: 'right' }, ui.canvas, ui.status, ui.note, ui.message, ui.params);
  document.body.append(bar, el('main', {}, left, right));
  examples.onchange = () => openExample(examples.value);
}

function say(text) {
  ui.message.textContent = text;
}

// --- Checking ---------------------------------------------------------------

function wordDiagnostic(d) {
  const head = `${d.file}:${d.line}:${d.column}: ${d.severity}: ${d.message}`;
  return d.hint ? `${head}\n    ${d.hint}` : head;
}

function showChecked(checked) {
  shown.ok = checked.ok;
  markDiagnostics(editor, checked.diagnostics, SCENE_FILE);
  const lines = checked.diagnostics.map(wordDiagnostic);
  if (checked.error) lines.push(checked.error);
  ui.diagnostics.textContent = lines.join('\n');
  ui.diagnostics.className = checked.ok ? 'ok' : 'errors';
}

// Checks `text` and, when it draws, draws it. `keepView` keeps the turn.
async function setScene(text, keepView) {
  let checked;
  try {
    checked = await client.call('setScene', { text, keepView });
  } catch (error) {
    checked = { ok: false, diagnostics: [], error: String(error.message || error) };
  }
  shown.compiling = false;
  showChecked(checked);
  if (checked.ok) {
    shown.sceneText = text;
    await refreshStatus();
    await draw({ full: true });
  }
  return { ok: checked.ok, diagnostics: checked.diagnostics };
}

let checkTimer = null;
function edited(text) {
  clearTimeout(checkTimer);
  checkTimer = setTimeout(() => setScene(text, true), CHECK_PAUSE_MS);
}

// --- The picture ------------------------------------------------------------

async function refreshStatus() {
  const status = await client.call('status');
  showBackend(status);
  shown.view = status.view;
  shown.width = status.width;
  shown.height = status.height;
  shown.params = status.params;
  ui.canvas.width = status.width;
  ui.canvas.height = status.height;
  showParams();
}

// The backend that drew, and the notes the wasm made (a fallback, a
// shallower tree, a lost device).
function showBackend(status) {
  shown.backend = status.backend;
  shown.adapter = status.backend === 'gpu' ? status.adapter || client.started.gpu.adapter : null;
  shown.label = status.backend === 'gpu' ? `WebGPU: ${shown.adapter}` : status.label;
  for (const note of status.notes) say(note);
}

let secondsPerPixel = 0;
let lastInput = 0;
let drawing = false;
let wanted = null;

// Draws the current view: a reduced preview while input goes on (sized
// as the viewer sizes it to its frame budget), the full picture once it
// is quiet. Requests made while one draws coalesce into one.
async function draw({ full }) {
  wanted = { full: full || (wanted && wanted.full) };
  if (drawing) return;
  drawing = true;
  try {
    while (wanted) {
      const request = wanted;
      wanted = null;
      await flushDrag();
      const interacting = !request.full && performance.now() - lastInput < SETTLE_MS;
      let [width, height] = [shown.width, shown.height];
      if (interacting) [width, height] = previewSize(width, height);
      const frame = await client.call('render', { width, height });
      showBackend(frame.status);
      secondsPerPixel = frame.ms / 1000 / (frame.width * frame.height);
      paint(frame);
      shown.frame = { width: frame.width, height: frame.height, preview: interacting, ms: frame.ms };
      ui.canvas.dataset.preview = interacting ? '1' : '0';
      if (interacting) {
        setTimeout(() => draw({ full: false }), SETTLE_MS);
      } else {
        shown.frameMs = frame.ms;
        await refreshShare();
      }
      showStatus();
    }
  } catch (error) {
    say(error instanceof Stopped ? `${error.message}: the picture is the last one drawn` : String(error.message));
    wanted = null;
  } finally {
    drawing = false;
  }
}

// The viewer's preview size (src/view/preview.rs): the area divided by
// the least whole number, at most 8, that brings a frame within 40 ms.
function previewSize(width, height) {
  const cost = secondsPerPixel * width * height;
  const divisor = Math.min(Math.max(Math.ceil(Math.sqrt(cost / 0.04)), 1), 8) || 1;
  return [Math.ceil(width / divisor), Math.ceil(height / divisor)];
}

const offscreen = document.createElement('canvas');
function paint({ rgba, width, height }) {
  offscreen.width = width;
  offscreen.height = height;
  offscreen.getContext('2d').putImageData(new ImageData(new Uint8ClampedArray(rgba.buffer), width, height), 0, 0);
  const context = ui.canvas.getContext('2d');
  context.imageSmoothingEnabled = width === ui.canvas.width;
  context.drawImage(offscreen, 0, 0, ui.canvas.width, ui.canvas.height);
}

function showStatus() {
  if (shown.compiling) {
    ui.status.textContent = `${shown.label}: compiling shader…`;
    return;
  }
  const ms = shown.frameMs === null ? '' : `, ${shown.frameMs.toFixed(0)} ms a frame`;
  const frame = shown.frame && shown.frame.preview ? ` (preview ${shown.frame.width}x${shown.frame.height})` : '';
  ui.status.textContent = `${shown.label}, ${shown.view} view${ms}${frame}`;
}

// The worker's word on a call under way: what it does, or null when done.
function compiling(what) {
  shown.compiling = Boolean(what);
  showStatus();
}

// --- Input ------------------------------------------------------------------

const drag = { kind: null, dx: 0, dy: 0 };

async function flushDrag() {
  if (drag.dx === 0 && drag.dy === 0) return;
  const { kind, dx, dy } = drag;
  drag.dx = 0;
  drag.dy = 0;
  await client.call('drag', { kind, dx, dy });
}

// The viewer's drag kinds (src/view/controls.rs): right, or Shift with
// left, turns in 4D; middle, or Ctrl with left, orbits in 3D; left alone
// orbits in the slice view and turns the cube in the volume view.
function dragKind(event) {
  if (event.buttons & 2) return 'turn4';
  if (event.buttons & 4) return 'orbit';
  if (!(event.buttons & 1)) return null;
  if (event.shiftKey) return 'turn4';
  if (event.ctrlKey || event.metaKey) return 'orbit';
  return shown.view === 'volume' ? 'cube' : 'orbit';
}

function bindInput() {
  const canvas = ui.canvas;
  canvas.addEventListener('contextmenu', (event) => event.preventDefault());
  canvas.addEventListener('pointerdown', (event) => {
    canvas.setPointerCapture(event.pointerId);
    canvas.focus();
  });
  canvas.addEventListener('pointermove', (event) => {
    const kind = dragKind(event);
    if (!kind || (event.movementX === 0 && event.movementY === 0)) return;
    if (drag.kind !== kind) drag.dx = drag.dy = 0;
    drag.kind = kind;
    drag.dx += event.movementX;
    drag.dy += event.movementY;
    lastInput = performance.now();
    draw({ full: false });
  });
  canvas.addEventListener(
    'wheel',
    (event) => {
      event.preventDefault();
      const scale = [1 / POINTS_PER_NOTCH, 1, NOTCHES_PER_PAGE][event.deltaMode] || 1;
      lastInput = performance.now();
      act('wheel', { notches: -event.deltaY * scale }, false);
    },
    { passive: false },
  );
  canvas.addEventListener('keydown', (event) => {
    if (event.ctrlKey || event.altKey || event.metaKey) return;
    const keys = {
      PageUp: ['hyperplane', { steps: 1 }],
      PageDown: ['hyperplane', { steps: -1 }],
      r: ['reset'],
      R: ['reset'],
      Home: ['reset'],
      v: ['toggleView'],
      V: ['toggleView'],
    };
    const action = keys[event.key];
    if (!action) return;
    event.preventDefault();
    act(action[0], action[1] || {});
  });
}

async function act(op, args = {}, full = true) {
  try {
    await client.call(op, args);
    if (op === 'toggleView') await refreshStatus();
    await draw({ full });
  } catch (error) {
    say(String(error.message || error));
  }
}

function showParams() {
  ui.params.replaceChildren(
    ...shown.params.map((param) => {
      const value = el('span', { textContent: param.value.toPrecision(4) });
      const slider = el('input', {
        type: 'range',
        min: param.min,
        max: param.max,
        step: (param.max - param.min) / 1000,
        value: param.value,
      });
      slider.dataset.param = param.name;
      slider.oninput = async () => {
        value.textContent = Number(slider.value).toPrecision(4);
        lastInput = performance.now();
        await setParam(param.name, Number(slider.value), false);
      };
      slider.onchange = () => draw({ full: true });
      return el('label', {}, `${param.name} `, slider, value);
    }),
  );
}

async function setParam(name, value, full) {
  await client.call('set', { name, value });
  const param = shown.params.find((p) => p.name === name);
  if (param && typeof value === 'number') param.value = value;
  await draw({ full });
}

// --- Files and links --------------------------------------------------------

function download(name, blob) {
  const a = el('a', { href: URL.createObjectURL(blob), download: name });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

async function renderPng({ width, height } = {}) {
  const bytes = await client.call('png', { width: width || shown.width, height: height || shown.height });
  showBackend(await client.call('status'));
  return bytes;
}

async function savePng() {
  download('imp4.png', new Blob([await renderPng()], { type: 'image/png' }));
}

async function savedScene() {
  try {
    return await client.call('savedScene');
  } catch (error) {
    return shown.sceneText;
  }
}

async function saveScene() {
  download('scene.imp4', new Blob([await savedScene()], { type: 'text/plain' }));
}

async function refreshShare() {
  const text = await savedScene();
  const base = location.href.startsWith('file:') ? 'https://example.invalid/' : location.href.split(/[?#]/)[0];
  shown.share = `${base}#scene=${await encodeScene(text)}`;
}

async function share() {
  await refreshShare();
  if (shown.share.length > MAX_LINK_CHARS) {
    say(`the scene is too long for a practical link (${shown.share.length} characters); use "Download page" instead`);
    return;
  }
  try {
    await navigator.clipboard.writeText(shown.share);
    say('the link is copied');
  } catch {
    say(shown.share);
  }
  history.replaceState(null, '', shown.share);
}

async function savePage() {
  download('imp4-scene.html', new Blob([await standalone()], { type: 'text/html' }));
}

// The page as one HTML file: the script and the wasm inline, the scene
// with its view as the one to open (docs/web.md).
async function standalone() {
  const script = await ownScript();
  const wasm = base64(new Uint8Array(window.__imp4_wasm));
  const scene = JSON.stringify(await savedScene()).replace(/</g, '\\u003c');
  return [
    '<!doctype html>',
    '<html lang="en"><head><meta charset="utf-8"><title>imp4 scene</title><link rel="icon" href="data:,"></head><body>',
    `<script>window.IMP4_WASM_BASE64 = "${wasm}"; window.IMP4_SCENE = ${scene};</script>`,
    `<script id="imp4-script">${script.replace(/<\/script/gi, '<\\/script')}</script>`,
    '</body></html>',
    '',
  ].join('\n');
}

async function ownScript() {
  const inline = document.getElementById('imp4-script');
  if (inline) return inline.textContent;
  const response = await fetch(document.querySelector('script[src$="imp4.js"]').src);
  return response.text();
}

function base64(bytes) {
  let binary = '';
  for (let i = 0; i < bytes.length; i += 0x8000) {
    binary += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  }
  return btoa(binary);
}

async function loadWasm() {
  if (window.IMP4_WASM_BASE64) {
    return Uint8Array.from(atob(window.IMP4_WASM_BASE64), (c) => c.charCodeAt(0)).buffer;
  }
  const here = document.querySelector('script[src$="imp4.js"]').src;
  const response = await fetch(new URL('imp4_web_bg.wasm', here));
  if (!response.ok) throw new Error(`cannot load the wasm: ${response.status}`);
  return response.arrayBuffer();
}

async function openExample(name) {
  const found = client.examples.find(([n]) => n === name);
  if (!found) {
    say(`no example named "${name}"`);
    return { ok: false, diagnostics: [] };
  }
  ui.examples.value = name;
  setText(editor, found[1]);
  return setScene(found[1], false);
}

// The scene to open first: the standalone page's, a link's, an example's.
async function firstScene() {
  if (window.IMP4_SCENE) return { text: window.IMP4_SCENE };
  const asked = linked(location);
  if (asked.scene) {
    try {
      return { text: await decodeScene(asked.scene, client.started.maxSceneBytes) };
    } catch (error) {
      say(`cannot open the link: ${error.message}`);
    }
  }
  if (asked.example) return { example: asked.example };
  return { example: DEFAULT_EXAMPLE };
}

async function main() {
  layout();
  const wasm = await loadWasm();
  window.__imp4_wasm = wasm;
  client = new Client(wasm, budgetSeconds(), { bufferCap: bufferCap(), onProgress: compiling });
  const { examples, gpu } = await client.start();
  ui.examples.replaceChildren(...examples.map(([name]) => el('option', { value: name, textContent: name })));
  editor = makeEditor(ui.editorPane, '', edited);
  bindInput();
  ui.note.textContent = backendNote(gpu);
  const first = await firstScene();
  if (first.example) {
    const opened = await openExample(first.example);
    if (!opened.ok && !client.examples.some(([n]) => n === first.example)) await openExample(DEFAULT_EXAMPLE);
  } else {
    setText(editor, first.text);
    await setScene(first.text, false);
  }
}

function budgetSeconds() {
  const asked = Number(new URLSearchParams(location.search).get('budget'));
  return asked >= 1 && asked <= 600 ? asked : DEFAULT_BUDGET_SECONDS;
}

// `?max-buffer=BYTES`: the tests' cap on the GPU's storage buffers, below
// the device's own limit, to reach it with small trees.
function bufferCap() {
  const asked = Number(new URLSearchParams(location.search).get('max-buffer'));
  return Number.isInteger(asked) && asked > 0 ? asked : 0;
}

// The page's one line on the backend: WebGPU and its adapter, or the CPU
// and why.
function backendNote(gpu) {
  if (gpu.backend === 'gpu') return `Drawing on WebGPU: ${gpu.adapter}.`;
  const reason = gpu.reason.charAt(0).toUpperCase() + gpu.reason.slice(1);
  return `${reason}: drawing on the CPU, in WebAssembly.`;
}

function picturePng(bytes) {
  return `data:image/png;base64,${base64(new Uint8Array(bytes))}`;
}

const ready = main();

window.imp4 = {
  ready,
  async setScene(text) {
    await ready;
    setText(editor, text);
    clearTimeout(checkTimer);
    return setScene(text, false);
  },
  async render(size = {}) {
    await ready;
    try {
      return picturePng(await renderPng(size));
    } catch (error) {
      say(String(error.message || error));
      throw error;
    }
  },
  async set(name, value) {
    await ready;
    await setParam(name, value, true);
    if (name === 'view') await refreshStatus();
  },
  state() {
    return {
      backend: shown.backend,
      adapter: shown.adapter,
      compiling: shown.compiling,
      note: ui.note.textContent,
      message: ui.message.textContent,
      view: shown.view,
      frameMs: shown.frameMs,
      ok: shown.ok,
      frame: shown.frame,
    };
  },
  shareUrl() {
    return shown.share;
  },
  standalone,
  budgetSeconds,
  // Test hooks: not for embedding.
  testing: {
    async loseDevice() {
      await ready;
      await client.call('loseDevice');
    },
  },
};
