// The framing of the tracker plugin protocol (README.md, "Tracker plugin protocol"), shared
// by the bundled plugins: stdin carries newline-terminated JSON requests, each followed by
// `bytes` raw RGB bytes; stdout one JSON line per request. A handler's exception goes to
// stderr and is answered as {"frame", "error"}. Requests are handled one at a time, in order.
'use strict';

function send(obj) { process.stdout.write(JSON.stringify(obj) + '\n'); }

// handlers: {init(request), detect(request, pixels), landmarks(request, pixels)}; init sends
// its own ready message, detect and landmarks return the answer to send.
function serve(name, handlers) {
  // Chunks are joined once per message, so a large frame arriving in many pipe reads costs
  // one copy.
  let chunks = [];
  let total = 0;
  let pending = null;  // parsed header waiting for its payload
  let busy = Promise.resolve();

  function joined() {
    if (chunks.length > 1) chunks = [Buffer.concat(chunks, total)];
    return chunks.length ? chunks[0] : Buffer.alloc(0);
  }
  function consume(n) {
    const all = joined();
    const rest = all.subarray(n);
    chunks = rest.length ? [rest] : [];
    total = rest.length;
    return all.subarray(0, n);
  }
  async function handle(request, payload) {
    try {
      if (request.op === 'init') await handlers.init(request);
      else if (request.op === 'detect') send(await handlers.detect(request, payload));
      else if (request.op === 'landmarks') send(await handlers.landmarks(request, payload));
      else throw new Error(`unknown operation '${request.op}'`);
    } catch (e) {
      process.stderr.write(`${name} plugin: ${e.stack || e}\n`);
      send({ frame: request.frame === undefined ? -1 : request.frame, error: String(e.message || e) });
    }
  }
  function pump() {
    for (;;) {
      if (!pending) {
        const nl = joined().indexOf(10);
        if (nl < 0) return;
        const line = consume(nl + 1).toString('utf8').trim();
        if (!line) continue;
        try { pending = JSON.parse(line); } catch (e) {
          send({ frame: -1, error: `request is not JSON: ${line.slice(0, 80)}` }); continue;
        }
        pending.bytes = pending.bytes || 0;
      }
      if (total < pending.bytes) return;
      const request = pending;
      const payload = new Uint8Array(consume(request.bytes));  // copy: the chunk may be reused
      pending = null;
      busy = busy.then(() => handle(request, payload));
    }
  }
  process.stdin.on('data', (chunk) => { chunks.push(chunk); total += chunk.length; pump(); });
  process.stdin.on('end', () => { busy.then(() => process.exit(0)); });
}

module.exports = { send, serve };
