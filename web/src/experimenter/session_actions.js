// What the experimenter may do with a study session in each of its states,
// as the server's transition table allows it (server/experiments/study_states.hpp;
// tests/browser/experimenter_parts.test.mjs holds the two together).
const ALLOWED = {
  start: ['scheduled'],
  pause: ['running'],
  resume: ['paused'],
  abort: ['running', 'paused'],
  cancel: ['scheduled'],
};

export const ACTIONS = Object.keys(ALLOWED);

export function allowed(action, state) {
  return (ALLOWED[action] ?? []).includes(state);
}

// Running and paused sessions are watched; the others have ended or not begun.
export function live(state) {
  return state === 'running' || state === 'paused';
}
