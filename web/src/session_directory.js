// Chooses the session this console drives, through the HTTP API:
// ?session=N if given, else the newest active session, else a new one.

export class ApiError extends Error {
  // httpStatus is the response's status code, or 0 when no response came.
  constructor(message, httpStatus = 0) {
    super(message);
    this.httpStatus = httpStatus;
  }
}

async function requestJson(method, path, body) {
  let response;
  try {
    response = await fetch(path, {
      method,
      headers: body === undefined ? {} : { 'Content-Type': 'application/json' },
      body: body === undefined ? undefined : JSON.stringify(body),
    });
  } catch (err) {
    throw new ApiError(`${method} ${path} failed: server unreachable (${err.message})`);
  }
  let payload = null;
  try {
    payload = await response.json();
  } catch {
    // A non-JSON body is reported below with the status code alone.
  }
  if (!response.ok) {
    const detail = payload && typeof payload.error === 'string' ? payload.error : response.statusText;
    throw new ApiError(`${method} ${path} → ${response.status}: ${detail}`, response.status);
  }
  return payload;
}

function requireSession(value, where) {
  if (!value || !Number.isInteger(value.id) || typeof value.status !== 'string') {
    throw new ApiError(`${where} did not return a session object`);
  }
  return value;
}

export class SessionDirectory {
  // GET /api/health: {status, uptime_s, ...}.
  async health() {
    const health = await requestJson('GET', '/api/health');
    if (!health || typeof health.uptime_s !== 'number') throw new ApiError('GET /api/health did not return uptime_s');
    return health;
  }

  async get(id) {
    return requireSession(await requestJson('GET', `/api/sessions/${id}`), `GET /api/sessions/${id}`);
  }

  // `search` is the page's query string; an explicit id is used even if ended,
  // so that the HUD can say so instead of silently driving another session.
  // The session comes with `join_token` when this page has it: given as
  // ?token= with ?session=, or from making the session itself; and with
  // `watch_token` when the page was given the session's watch link
  // (?session=N&watch=…), which watches it.
  async choose(search) {
    const params = new URLSearchParams(search);
    const wanted = params.get('session');
    if (wanted !== null) {
      if (!/^\d+$/.test(wanted)) throw new ApiError(`?session=${wanted} is not a session number`);
      const token = params.get('token');
      if (token !== null && !/^[A-Za-z0-9_-]{32,}$/.test(token)) {
        throw new ApiError('?token= is not a join token (32 or more letters, digits, _ or -)');
      }
      const watch = params.get('watch');
      if (watch !== null && !/^[A-Za-z0-9_-]{32,}$/.test(watch)) {
        throw new ApiError('?watch= is not a watch token (32 or more letters, digits, _ or -)');
      }
      return { ...(await this.get(Number(wanted))), join_token: token, watch_token: watch };
    }
    const list = await requestJson('GET', '/api/sessions');
    if (!list || !Array.isArray(list.sessions)) throw new ApiError('GET /api/sessions did not return {"sessions": [...]}');
    // Ids grow with creation time, so the highest active id is the newest
    // active session whatever order the list comes in.
    const active = list.sessions
      .filter((s) => s && s.status === 'active' && Number.isInteger(s.id))
      .reduce((best, s) => (best === null || s.id > best.id ? s : best), null);
    if (active) return requireSession(active, 'GET /api/sessions');
    return requireSession(await requestJson('POST', '/api/sessions', {}), 'POST /api/sessions');
  }
}
