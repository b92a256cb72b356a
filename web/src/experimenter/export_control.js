// Export buttons for a study, a study session or a trial: CSV (a zip) or
// JSON lines. The server builds the file while the page polls its progress
// (rows done of rows total); when done, the file is fetched with the token
// and handed to the browser as a download at once (through a Blob URL, since
// a plain link cannot carry the Authorization header): one click, one file.
// A link to fetch it again stays beside the bar.
import { h } from './dom.js';

const POLL_MS = 500;
const FORMATS = [['csv', 'CSV (zip)', 'CSV'], ['jsonl', 'JSON lines', 'JSONL']];

export class ExportControl {
  // app: {api, canWrite}; scope: 'study' | 'study_session' | 'trial'; id;
  // compact: short labels, for a table row.
  constructor(app, { scope, id, compact = false }) {
    this.app = app;
    this.scope = scope;
    this.id = id;
    this.timer = null;
    const write = app.canWrite();
    this.status = h('span', { class: 'export-status', role: 'status' });
    this.element = h('span', { class: 'export', dataset: { exportScope: scope, exportId: id } },
      FORMATS.map(([format, label, short]) => h('button', {
        type: 'button', disabled: !write, dataset: { write: '', exportFormat: format },
        title: write ? `export as ${label}` : 'observer: read-only', on: { click: () => this.start(format) },
      }, compact ? short : `export ${label}`)),
      this.status);
  }

  show(...children) {
    this.status.replaceChildren(...children);
  }

  async start(format) {
    clearTimeout(this.timer);
    try {
      const job = await this.app.api.post('/api/exports', { scope: this.scope, id: this.id, format });
      this.show(h('progress', { max: 1, value: 0 }), ' starting');
      this.poll(job.id);
    } catch (err) {
      this.show(h('span', { class: 'error-text' }, `export refused: ${err.message}`));
    }
  }

  async poll(jobId) {
    let job;
    try {
      job = await this.app.api.get(`/api/exports/${jobId}`);
    } catch (err) {
      this.show(h('span', { class: 'error-text' }, `export ${jobId}: ${err.message}`));
      return;
    }
    if (job.state === 'failed') {
      this.show(h('span', { class: 'error-text' }, `export failed: ${job.error ?? 'no reason given'}`));
      return;
    }
    const total = job.rows_total > 0 ? job.rows_total : 1;
    const done = job.state === 'done' ? total : Math.min(job.rows_done, total);
    const bar = h('progress', { max: total, value: done, dataset: { rowsDone: job.rows_done, rowsTotal: job.rows_total } });
    if (job.state !== 'done') {
      this.show(bar, ` ${job.rows_done} of ${job.rows_total} rows`);
      this.timer = setTimeout(() => this.poll(jobId), POLL_MS);
      return;
    }
    const link = h('a', { href: '#', class: 'export-download', on: { click: (e) => { e.preventDefault(); this.download(jobId); } } }, 'download again');
    this.show(bar, ` ${job.rows_total} rows, ${job.bytes} bytes `, link);
    await this.download(jobId);
  }

  async download(jobId) {
    try {
      const { blob, name } = await this.app.api.file(`/api/exports/${jobId}/file`);
      const url = URL.createObjectURL(blob);
      const a = h('a', { href: url, download: name ?? `leadtime-export-${jobId}.zip` });
      document.body.append(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(url), 10000);
    } catch (err) {
      this.show(h('span', { class: 'error-text' }, `download failed: ${err.message}`));
    }
  }
}
