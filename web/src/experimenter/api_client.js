// The experimenter pages' HTTP client: JSON in and out, the token (the
// experimenter's or an observer's, kept in sessionStorage) on every request,
// and a refusal as an ApiError with the server's message and the field it
// names. A 401 or 403 also tells the page, which asks for the token again.
import { fieldOf } from './field_error.js';

export const TOKEN_KEY = 'leadtime.experimenterToken';

export class ApiError extends Error {
  // status: the HTTP status, 0 when no answer came; field: the body field the message names, or null.
  constructor(message, status = 0) {
    super(message);
    this.status = status;
    this.field = fieldOf(message);
  }
}

function safeSession() {
  try {
    return window.sessionStorage;
  } catch {
    return null; // storage refused (a sandboxed frame): the token lasts as long as the page
  }
}

// The server's word in a refusal: its JSON body's error, or the status text.
async function messageOf(response) {
  try {
    const payload = await response.json();
    if (typeof payload?.error === 'string') return payload.error;
  } catch {
    // not JSON: the status says it
  }
  return response.statusText;
}

export class ApiClient {
  // onRefused(message, status): the server refused the token (401 missing, 403 wrong).
  constructor({ storage = safeSession(), onRefused = () => {} } = {}) {
    this.storage = storage;
    this.memoryToken = null;
    this.onRefused = onRefused;
  }

  get token() {
    return this.storage ? this.storage.getItem(TOKEN_KEY) : this.memoryToken;
  }

  setToken(token) {
    const t = token?.trim() || null;
    if (this.storage) {
      if (t) this.storage.setItem(TOKEN_KEY, t);
      else this.storage.removeItem(TOKEN_KEY);
    } else {
      this.memoryToken = t;
    }
  }

  headers(body, token = this.token) {
    const headers = {};
    if (body !== undefined) headers['Content-Type'] = 'application/json';
    if (token) headers.Authorization = `Bearer ${token}`;
    return headers;
  }

  async send(method, path, body, token = this.token) {
    try {
      return await fetch(path, { method, headers: this.headers(body, token), body: body === undefined ? undefined : JSON.stringify(body) });
    } catch (err) {
      throw new ApiError(`${method} ${path}: server unreachable (${err.message})`);
    }
  }

  async refusal(method, path, response) {
    const message = await messageOf(response);
    if (response.status === 401 || response.status === 403) this.onRefused(message, response.status);
    return new ApiError(message, response.status);
  }

  async request(method, path, body) {
    const response = await this.send(method, path, body);
    if (!response.ok) throw await this.refusal(method, path, response);
    try {
      return await response.json();
    } catch {
      throw new ApiError(`${method} ${path} → ${response.status}: the answer is not JSON`, response.status);
    }
  }

  // Whose `token` is (GET /api/access asked with it), before the page takes
  // it: the answer, or an ApiError with the server's refusal. Neither kept
  // nor reported as the page's token refused.
  async probe(token) {
    const t = token?.trim();
    if (!t) throw new ApiError('no token given');
    const response = await this.send('GET', '/api/access', undefined, t);
    if (!response.ok) throw new ApiError(await messageOf(response), response.status);
    return response.json();
  }

  get(path) {
    return this.request('GET', path);
  }

  post(path, body = {}) {
    return this.request('POST', path, body);
  }

  patch(path, body) {
    return this.request('PATCH', path, body);
  }

  delete(path) {
    return this.request('DELETE', path);
  }

  // A file the server only gives with the token: fetched, then a Blob.
  // A file: its bytes and the name the server gives it (Content-Disposition).
  async file(path) {
    const response = await this.send('GET', path);
    if (!response.ok) throw await this.refusal('GET', path, response);
    const disposition = response.headers.get('content-disposition') ?? '';
    const name = /filename="([^"]+)"/.exec(disposition)?.[1] ?? null;
    return { blob: await response.blob(), name };
  }
}
