// A WebSocket to the server for API tests: opened with the frames it gets
// (JSON), or refused with the HTTP status and body of the refused upgrade.

import WebSocket from 'ws';

// Resolves with {ws, frames}; rejects with an Error carrying `status` and
// `body` when the server refuses the upgrade.
export function openSocket(url) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(url);
    const frames = [];
    ws.on('message', (data) => frames.push(JSON.parse(data.toString())));
    ws.once('open', () => resolve({ ws, frames }));
    ws.once('error', reject);
    ws.once('unexpected-response', (_req, res) => {
      let body = '';
      res.on('data', (c) => { body += c; });
      res.on('end', () => reject(Object.assign(new Error(`HTTP ${res.statusCode} ${body}`), { status: res.statusCode, body })));
    });
  });
}

// 101 when the upgrade is taken (the socket is closed again), else the refusal's status.
export async function upgradeStatus(url) {
  try {
    const { ws } = await openSocket(url);
    ws.close();
    return 101;
  } catch (err) {
    if (err.status === undefined) throw err;
    return err.status;
  }
}
