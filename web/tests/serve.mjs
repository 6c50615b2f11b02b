// Serves a built site (target/web) on 127.0.0.1 for the browser scripts
// (browser.mjs, pipelines.mjs): its files by name, and `/blank`, an empty
// page of the same origin (a secure context, where WebGPU is offered).
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';

const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm' };

// Resolves to the server and the site's URL, ending in '/'.
export async function serveSite(dir) {
  const root = path.resolve(dir);
  const server = http.createServer((request, response) => {
    const name = decodeURIComponent(new URL(request.url, 'http://x').pathname).replace(/^\/+/, '') || 'index.html';
    if (name === 'blank') {
      response.writeHead(200, { 'Content-Type': 'text/html' }).end('<html></html>');
      return;
    }
    const file = path.join(root, name);
    if (!file.startsWith(root) || !fs.existsSync(file)) {
      response.writeHead(404).end();
      return;
    }
    response.writeHead(200, { 'Content-Type': TYPES[path.extname(file)] || 'application/octet-stream' });
    response.end(fs.readFileSync(file));
  });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  return { server, site: `http://127.0.0.1:${server.address().port}/` };
}
