// The word of the server on an action, shown beside what caused it (the
// row or the button), not in a banner far away, and gone at the next action.
// A panel keeps one ActionErrors; each action has a key ("start 7", "redo 12").
import { h } from './dom.js';

export class ActionErrors {
  constructor() {
    this.messages = new Map(); // key → {text, kind}
  }

  clear() {
    this.messages.clear();
  }

  // Runs `action` after clearing every earlier message; a refusal it throws
  // is kept under `key`, prefixed with `what`. True when it went through.
  async run(key, what, action) {
    this.clear();
    try {
      await action();
      return true;
    } catch (err) {
      this.messages.set(key, { text: `${what}: ${err.message}`, kind: 'error' });
      return false;
    }
  }

  // Something the action achieved, said in the same place.
  say(key, text) {
    this.messages.set(key, { text, kind: 'info' });
  }

  // The message's element for `key`, or null when there is none.
  element(key) {
    const m = this.messages.get(key);
    if (!m) return null;
    return h('span', { class: `action-message action-${m.kind}`, role: m.kind === 'error' ? 'alert' : 'status', dataset: { actionKey: key } }, m.text);
  }
}
