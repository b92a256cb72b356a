import { ApiClient } from './experimenter/api_client.js';
import { StudiesPanel } from './experimenter/studies_panel.js';
import { StudyPage } from './experimenter/study_page.js';
import { TokenPanel } from './experimenter/token_panel.js';

// Wires the experimenter pages together: the token, the list of studies
// and the selected study (#study=ID, and #monitor=ID for the session being
// watched), all from the HTTP API.

const byId = (id) => document.getElementById(id);
const noticeBox = byId('notice');

function notice(message, kind = 'error') {
  noticeBox.hidden = !message;
  noticeBox.textContent = message ?? '';
  noticeBox.dataset.kind = kind;
}

const api = new ApiClient({ onRefused: (message, status) => tokens.refused(message, status) });
const app = {
  api,
  canWrite: () => tokens.canWrite,
  notice,
  studiesChanged: () => studies.load(),
};
const studies = new StudiesPanel(byId('studies'), app);
const page = new StudyPage(byId('study'), app);

function route() {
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

// A new token, or none: the write controls follow, on every panel.
async function reload() {
  tokens.showRole();
  notice(null);
  await studies.load().catch((err) => notice(err.message));
  await route();
}

const tokens = new TokenPanel({
  form: byId('token-form'), input: byId('token-input'), error: byId('token-error'),
  role: byId('role'), button: byId('token-button'), observe: byId('observe-button'),
}, api, reload);

// Read-only view of the page's state for tests and for debugging in devtools.
Object.defineProperty(window, 'leadtimeExperimenter', {
  value: Object.freeze({
    get canWrite() { return tokens.canWrite; },
    get studyId() { return page.study?.id ?? null; },
    get trials() { return page.trials ? page.trials.trials.map((t) => ({ ...t })) : []; },
  }),
});

window.addEventListener('hashchange', () => route());
reload();
