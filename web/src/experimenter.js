import { ApiClient } from './experimenter/api_client.js';
import { clear, h } from './experimenter/dom.js';
import { StudiesPanel } from './experimenter/studies_panel.js';
import { StudyPage } from './experimenter/study_page.js';
import { ObserverTokensPanel } from './experimenter/observer_tokens_panel.js';
import { TokenPanel, tokenFromLink } from './experimenter/token_panel.js';

// Wires the experimenter pages together: the token, the list of studies
// and the selected study (#study=ID, and #monitor=ID for the session being
// watched), the experimenter's observer tokens, all from the HTTP API.

const byId = (id) => document.getElementById(id);
const noticeBox = byId('notice');

function notice(message, kind = 'error') {
  noticeBox.hidden = !message;
  noticeBox.textContent = message ?? '';
  noticeBox.dataset.kind = kind;
}

const api = new ApiClient({ onRefused: (message, status) => tokens.refused(message, status) });
// A link with ?token= (an observer's, from the experimenter) gives this tab its token.
const linked = tokenFromLink(location, history);
if (linked) api.setToken(linked);
const app = {
  api,
  canWrite: () => tokens.canWrite,
  canRead: () => tokens.canRead,
  notice,
  studiesChanged: () => studies.load(),
};
const studies = new StudiesPanel(byId('studies'), app);
const page = new StudyPage(byId('study'), app);
const observerTokens = new ObserverTokensPanel(byId('observer-tokens'), app);

function route() {
  if (!tokens.canRead) {
    page.close();
    clear(byId('study'), h('p', { class: 'muted', id: 'needs-token' },
      'The study data need a token: the experimenter\'s, or an observer token the experimenter made for you.'));
    return Promise.resolve();
  }
  const params = new URLSearchParams(location.hash.slice(1));
  const study = Number(params.get('study'));
  const monitor = Number(params.get('monitor')) || null;
  studies.select(study || null);
  if (!study) {
    page.close();
    byId('study').replaceChildren();
    byId('study').append(Object.assign(document.createElement('p'), { className: 'muted', textContent: 'choose a study, or make one' }));
    return Promise.resolve();
  }
  return page.open(study, monitor).catch((err) => notice(err.message));
}

// A new token, or none: the panels follow, their write controls too.
async function reload() {
  tokens.showRole();
  notice(null);
  if (tokens.canRead) await studies.load().catch((err) => notice(err.message));
  else studies.hide();
  await observerTokens.show(tokens.canWrite).catch((err) => notice(err.message));
  await route();
}

const tokens = new TokenPanel({
  form: byId('token-form'), input: byId('token-input'), error: byId('token-error'),
  role: byId('role'), button: byId('token-button'),
}, api, reload);

// Read-only view of the page's state for tests and for debugging in devtools.
Object.defineProperty(window, 'leadtimeExperimenter', {
  value: Object.freeze({
    get canWrite() { return tokens.canWrite; },
    get role() { return tokens.role; },
    get studyId() { return page.study?.id ?? null; },
    get trials() { return page.trials ? page.trials.trials.map((t) => ({ ...t })) : []; },
  }),
});

// The banner says only what stops a page loading (an action's refusal is
// shown beside the action); the next page chosen clears it.
window.addEventListener('hashchange', () => {
  notice(null);
  route();
});
tokens.check().then(reload);
