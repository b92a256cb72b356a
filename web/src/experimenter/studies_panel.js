// The list of studies (archived ones marked) and the form that makes one
// from a protocol template with a name and a seed.
import { clear, h, writeButton } from './dom.js';
import { fieldRow, formBody, formError, numberInput, onSubmit, select } from './forms.js';

export class StudiesPanel {
  // app: {api, canWrite, open(studyId)}
  constructor(root, app) {
    this.root = root;
    this.app = app;
    this.studies = [];
    this.protocols = [];
    this.selected = null;
  }

  async load() {
    const [studies, protocols] = await Promise.all([this.app.api.get('/api/studies'), this.app.api.get('/api/protocols')]);
    this.studies = studies.studies;
    this.protocols = protocols.protocols;
    this.render();
  }

  // Without a token: nothing of the studies.
  hide() {
    this.studies = [];
    clear(this.root, h('h2', {}, 'Studies'), h('p', { class: 'muted' }, 'enter a token to see the studies'));
  }

  select(id) {
    this.selected = id;
    for (const li of this.root.querySelectorAll('li[data-study-id]')) li.classList.toggle('selected', Number(li.dataset.studyId) === id);
  }

  render() {
    const list = h('ul', { class: 'study-list' }, this.studies.map((s) => h('li', {
      dataset: { studyId: s.id, status: s.status },
      class: s.id === this.selected ? 'selected' : '',
    },
    h('a', { href: `#study=${s.id}` }, s.name),
    h('span', { class: 'muted' }, ` ${s.protocol_name} · ${s.subjects} subject${s.subjects === 1 ? '' : 's'}`),
    s.status === 'archived' ? h('span', { class: 'badge-archived' }, 'archived') : null)));
    clear(this.root, h('h2', {}, 'Studies'), this.studies.length ? list : h('p', { class: 'muted' }, 'no studies yet'), this.createForm());
  }

  createForm() {
    const write = this.app.canWrite();
    const form = h('form', { id: 'study-form', class: 'stack', noValidate: true },
      h('h3', {}, 'New study'),
      fieldRow('name', h('input', { type: 'text', required: true, maxLength: 200 }), 'name'),
      fieldRow('protocol', select(this.protocols.map((p) => [p.name, `${p.name} (${p.trials_per_subject} trials per subject)`])), 'protocol'),
      fieldRow('seed', numberInput({ min: 0, step: 1, placeholder: 'random' }), 'seed'),
      writeButton(write, 'create study', null, { type: 'submit' }),
      formError());
    return onSubmit(form, async () => {
      const study = await this.app.api.post('/api/studies', formBody(form));
      await this.load();
      location.hash = `study=${study.id}`;
    });
  }
}
