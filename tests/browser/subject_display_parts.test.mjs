// The subject's display in node (web/src/subject_display.js): the words for
// each trial state in each room, who gets the subject's view, the sticky
// uninformed view, and Ready only while the run waits for it.

import assert from 'node:assert/strict';
import { test } from 'node:test';
import { trialText } from '../../web/src/hud.js';
import { TRIAL_STATES } from '../../web/src/state_frame.js';
import { isSubjectConsole, SubjectDisplay, subjectTrialText } from '../../web/src/subject_display.js';

// Just enough of a document for SubjectDisplay: elements by id, made on first use.
function fakeDocument() {
  const elements = new Map();
  const listeners = new Map();
  return {
    elements,
    body: { dataset: {} },
    getElementById(id) {
      if (!elements.has(id)) {
        elements.set(id, {
          id, textContent: '', hidden: true, disabled: false, title: '', dataset: {},
          addEventListener: (type, fn) => listeners.set(`${id}/${type}`, fn),
        });
      }
      return elements.get(id);
    },
    click(id) {
      listeners.get(`${id}/click`)();
    },
  };
}

const subject = { code: 'S01', stereo: {} };
const catchingState = (trial, { informed = false, assisted = false } = {}) => ({
  trial, catching: { informed, arm: { joints_rad: [0, 0, 0, 0, 0, 0], assisted, mode: 'automatic' }, ball: null, trajectory: null, last_throw: null },
});

test('every trial state has a subject\'s words, in each room, and the count is the one counter', () => {
  for (const state of TRIAL_STATES) {
    for (const room of ['catching', 'driving']) {
      const { now } = subjectTrialText({ state }, room);
      assert.ok(now.length > 3, `${state} in ${room}: "${now}"`);
      assert.doesNotMatch(now, /automatic|assist|robot|_/i, `${state} in ${room}: "${now}"`);
    }
  }
  assert.deepEqual(subjectTrialText({ state: 'home_required', number: 3, of: 20 }, 'catching'),
    { count: 'Trial 3 of 20', now: 'Bring the can to the marked home position' });
  assert.equal(subjectTrialText({ state: 'home_required', message: 'drive to the start and stop there' }, 'driving').now, 'Drive to the start and stop there');
  assert.equal(subjectTrialText({ state: 'paused', message: 'Pause between sets' }, 'driving').now, 'Pause between sets');
  // The server's other messages are the experimenter's, not shown to the subject.
  assert.equal(subjectTrialText({ state: 'running', message: 'stopped: a write to the database failed' }, 'catching').now, 'Catch the ball!');
  assert.equal(subjectTrialText({ state: 'waiting_ready' }, 'catching').now, 'Read the instructions, then press Ready');
  assert.equal(subjectTrialText({ state: 'go' }, 'catching').count, '');
});

test('the technical HUD words the new states and the catching room\'s home', () => {
  assert.equal(trialText({ state: 'home_required', number: 4, of: 36 }, 'catching'), 'trial 4 of 36 · bring the can to the marked home position');
  assert.equal(trialText({ state: 'waiting_operator' }), 'waiting for the operator to connect');
  assert.match(trialText({ state: 'waiting_ready' }), /ready/);
});

test('only an operating console of a study\'s subject shows the subject\'s view', () => {
  assert.equal(isSubjectConsole({ state: 'go', subject }, 'operator', false), true);
  assert.equal(isSubjectConsole({ state: 'go', subject }, 'observer', false), false);
  assert.equal(isSubjectConsole({ state: 'go', subject }, 'operator', true), false);
  assert.equal(isSubjectConsole({ state: 'go' }, 'operator', false), false);
  assert.equal(isSubjectConsole(undefined, 'operator', false), false);
});

test('an uninformed subject\'s view stays uninformed, and stays the subject\'s, after the run', () => {
  const doc = fakeDocument();
  let ready = 0;
  const view = new SubjectDisplay(doc, { onReady: () => { ready += 1; } });
  const where = { role: 'operator', observing: false, room: 'catching' };
  const first = view.accept(catchingState({ state: 'running', number: 2, of: 9, subject }, { assisted: true }), where);
  assert.equal(view.active, true);
  assert.equal(doc.body.dataset.audience, 'subject');
  assert.equal(first.catching.arm.assisted, false);
  // The aborted run's last frame: no subject, the idle arm automatic and "informed".
  const after = view.accept(catchingState({ state: 'aborted' }, { informed: true, assisted: true }), where);
  assert.equal(view.active, true);
  assert.equal(after.catching.informed, false);
  assert.equal(after.catching.arm.assisted, false);
  assert.equal(doc.elements.get('subject-now').textContent, 'Stopped: please wait for the experimenter');
  assert.equal(ready, 0);
});

test('an informed subject sees the takeover; Ready only while the run waits, once', () => {
  const doc = fakeDocument();
  let ready = 0;
  const view = new SubjectDisplay(doc, { onReady: () => { ready += 1; } });
  const where = { role: 'operator', observing: false, room: 'catching' };
  const waiting = { state: 'waiting_ready', subject, instructions: 'Catch the balls. Press Ready.' };
  const shown = view.accept(catchingState(waiting, { informed: true, assisted: true }), where);
  assert.equal(shown.catching.arm.assisted, true);
  assert.equal(view.status().instructionsShown, true);
  assert.equal(view.status().readyShown, true);
  doc.click('ready-button');
  doc.click('ready-button');
  assert.equal(ready, 1, 'Ready sent twice');
  assert.equal(doc.elements.get('ready-button').disabled, true);
  view.accept(catchingState({ state: 'home_required', number: 1, of: 9, subject }, { informed: true }), where);
  assert.equal(view.status().instructionsShown, false);
  doc.click('ready-button');
  assert.equal(ready, 1, 'Ready sent outside waiting_ready');
  // The instructions again, on request.
  doc.click('instructions-button');
  assert.equal(view.status().instructionsShown, true);
  assert.equal(view.status().readyShown, false);
});
