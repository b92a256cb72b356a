// Times as the experimenter reads them: in the browser's own time zone, the
// zone named, whatever the server stored (UTC ISO strings such as notes'
// written_at, or nanosecond stamps of the server's wall clock). Pure but for
// the time zone the browser runs in (Intl's default, or `timeZone`).

const DATE_TIME = { year: 'numeric', month: '2-digit', day: '2-digit', hour: '2-digit', minute: '2-digit', second: '2-digit', hourCycle: 'h23', timeZoneName: 'short' };
const CLOCK = { hour: '2-digit', minute: '2-digit', second: '2-digit', fractionalSecondDigits: 3, hourCycle: 'h23', timeZoneName: 'short' };

// A Date from an ISO string, a nanosecond stamp (number, or string of digits), or null.
export function toDate(value) {
  if (value === null || value === undefined || value === '') return null;
  if (typeof value === 'number' || /^\d+$/.test(String(value))) {
    const ms = Number(value) / 1e6;
    return Number.isFinite(ms) ? new Date(ms) : null;
  }
  const d = new Date(String(value));
  return Number.isNaN(d.getTime()) ? null : d;
}

function parts(date, options, timeZone) {
  const out = {};
  for (const p of new Intl.DateTimeFormat('en-GB', { ...options, timeZone }).formatToParts(date)) out[p.type] = p.value;
  return out;
}

// "2026-12-24 12:53:05 EST"; '—' for none.
export function localDateTime(value, timeZone = undefined) {
  const d = toDate(value);
  if (!d) return '—';
  const p = parts(d, DATE_TIME, timeZone);
  return `${p.year}-${p.month}-${p.day} ${p.hour}:${p.minute}:${p.second} ${p.timeZoneName}`;
}

// "12:53:05.123 EST": a trial's start within its day; '—' for none.
export function localClock(value, timeZone = undefined) {
  const d = toDate(value);
  if (!d) return '—';
  const p = parts(d, CLOCK, timeZone);
  return `${p.hour}:${p.minute}:${p.second}.${p.fractionalSecond} ${p.timeZoneName}`;
}
