// The server's words on why a study session is in its state and on the
// database's health, as the schedule and the monitor show them. Pure but
// for the browser's time zone.
import { localDateTime } from './time_text.js';

// " (why)" after a state the server moved it to (state_reason), or ''.
export function reasonText(session) {
  return session?.state_reason ? ` (${session.state_reason})` : '';
}

// GET /api/health's database: ok or degraded, with the failures it had.
export function databaseText(health) {
  if (!health) return '—';
  const r = health.recorder ?? {};
  const waiting = health.database === 'degraded' ? ` (${r.pending} records waiting)` : '';
  const history = r.failed_commits > 0
    ? ` · ${r.failed_commits} failed commit${r.failed_commits === 1 ? '' : 's'}, the last at ${r.last_error_at ? localDateTime(r.last_error_at) : '?'}: ${r.last_error}`
    : '';
  return `${health.database}${waiting}${history}`;
}
