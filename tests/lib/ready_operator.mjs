// An operator console that only says "ready": it joins a live session with
// the join token and sends {"type":"ready"} whenever the study's trial row
// waits for it (state.trial.state "waiting_ready"), as the subject's console
// does once the subject has read the instructions. It sends no input: the
// arm stays where the session puts it (automatic catching, or home).

import { operatorUrl } from './stack.mjs';
import { openSocket } from './socket.mjs';

// `session`: {id, join_token} (a POST /api/sessions or study start reply,
// with id or session_id). Resolves once the socket is open; close() leaves.
export async function openReadyOperator(wsUrl, session) {
  const id = session.id ?? session.session_id;
  const { ws, frames } = await openSocket(operatorUrl(wsUrl, { id, join_token: session.join_token }));
  const seen = { readies: 0, states: [], errors: [] };
  let asked = false;
  ws.on('message', (data) => {
    const f = JSON.parse(data.toString());
    if (f.type === 'error') seen.errors.push(f.message);
    if (f.type !== 'state' || !f.trial) return;
    const s = f.trial.state;
    if (seen.states.at(-1) !== s) seen.states.push(s);
    // One ready per wait: the next state frame may still say waiting_ready.
    if (s === 'waiting_ready' && !asked) {
      ws.send(JSON.stringify({ type: 'ready' }));
      seen.readies += 1;
      asked = true;
    }
    if (s !== 'waiting_ready') asked = false;
  });
  const closed = new Promise((resolve) => ws.once('close', (code, reason) => resolve({ code, reason: reason.toString() })));
  return {
    ws, frames, seen, closed,
    async close() {
      if (ws.readyState === ws.OPEN || ws.readyState === ws.CONNECTING) ws.close();
      return closed;
    },
  };
}
