// Share links (docs/web.md): `#scene=` then the base64url, unpadded, of
// the raw-deflated UTF-8 scene text (CompressionStream('deflate-raw')).
// A link is untrusted: its text is inflated only up to the checker's own
// limit on a scene file (check::MAX_FILE_BYTES, which the wasm says).
// Longer links are not practical to paste or send; the page offers the
// page download instead.
export const MAX_LINK_CHARS = 8000;

function base64url(bytes) {
  let binary = '';
  for (let i = 0; i < bytes.length; i += 0x8000) {
    binary += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  }
  return btoa(binary).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}

function unbase64url(text) {
  if (!/^[A-Za-z0-9_-]*$/.test(text)) throw new Error('the link is not base64url');
  const binary = atob(text.replace(/-/g, '+').replace(/_/g, '/'));
  return Uint8Array.from(binary, (c) => c.charCodeAt(0));
}

async function drain(stream, limit) {
  const reader = stream.getReader();
  const chunks = [];
  let total = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    total += value.length;
    if (total > limit) {
      await reader.cancel();
      throw new Error(`the link's scene is longer than ${limit} bytes`);
    }
    chunks.push(value);
  }
  const out = new Uint8Array(total);
  let at = 0;
  for (const chunk of chunks) {
    out.set(chunk, at);
    at += chunk.length;
  }
  return out;
}

export async function encodeScene(text) {
  const input = new Blob([new TextEncoder().encode(text)]).stream();
  const deflated = await drain(input.pipeThrough(new CompressionStream('deflate-raw')), Infinity);
  return base64url(deflated);
}

export async function decodeScene(encoded, maxBytes) {
  const input = new Blob([unbase64url(encoded)]).stream();
  const bytes = await drain(input.pipeThrough(new DecompressionStream('deflate-raw')), maxBytes);
  return new TextDecoder('utf-8', { fatal: true }).decode(bytes);
}

// The scene a page's address names: `#scene=...` or `?example=NAME`.
export function linked(location) {
  const hash = new URLSearchParams(location.hash.replace(/^#/, ''));
  const query = new URLSearchParams(location.search);
  if (hash.has('scene')) return { scene: hash.get('scene') };
  if (query.has('example')) return { example: query.get('example') };
  return {};
}
