// What the monitor and the protocol summary say of a live session, in the
// experimenter's words: who is connected, its τv beside the protocol's,
// and whether its robot is simulated. Pure.

const plural = (n, one, many = `${one}s`) => `${n} ${n === 1 ? one : many}`;

// operator: the study session's {connected, ready} (null when not running,
// absent from an older server); session: GET /api/sessions/{id}, or null.
export function connectedText(operator, session) {
  const consoles = session?.consoles ?? null;
  const parts = [];
  const data = {};
  if (operator && Number.isInteger(operator.connected)) {
    data.operators = String(operator.connected);
    data.ready = String(Boolean(operator.ready));
    parts.push(operator.connected === 0
      ? 'no operator: the run waits'
      : `${plural(operator.connected, 'operator')} connected, ${operator.ready ? 'ready' : 'not ready yet'}`);
  } else if (consoles) {
    data.operators = String(consoles.operators);
    parts.push(consoles.operators === 0 ? 'no operator console' : `${plural(consoles.operators, 'operator console')}`);
  }
  if (consoles) {
    data.observers = String(consoles.observers);
    parts.push(`${plural(consoles.observers, 'observer')} watching`);
  }
  if (session?.haptics?.bridge) parts.push('a haptic bridge attached');
  return { text: parts.length ? parts.join(' · ') : '—', data };
}

// The live session's own τv and the protocol's; data.match says whether they agree.
export function tauText(session, protocol) {
  const want = protocol?.virtual_delay_ms;
  const have = session?.virtual_delay_ms;
  const wanted = Number.isFinite(want) ? `protocol ${want} ms` : 'protocol —';
  if (!Number.isFinite(have)) return { text: `live session — · ${wanted}`, data: { protocol: String(want ?? '') } };
  const match = Number.isFinite(want) && Math.abs(have - want) < 0.5;
  const warn = Number.isFinite(want) && !match ? ' · NOT the protocol\'s' : '';
  return { text: `live session ${have.toFixed(0)} ms · ${wanted}${warn}`, data: { live: String(have), protocol: String(want ?? ''), match: String(match) } };
}

// What the site's agent says of its robot (simulated_robot: true, false,
// or null until it has reported), beside what the protocol wishes.
export function siteRobotText(simulated) {
  if (simulated === true) return 'simulated robot (the agent says so)';
  if (simulated === false) return 'real robot';
  return 'not reported yet';
}

export function robotText(session, protocol) {
  // The agent's word lives with the live session: an ended one no longer says.
  if (session?.status === 'ended' && session?.simulated_robot == null) return 'not known: the live session has ended';
  const site = siteRobotText(session?.simulated_robot ?? null);
  const wish = protocol?.robot;
  return wish === 'real' && session?.simulated_robot === true ? `${site} · the protocol asks for a real robot` : site;
}
