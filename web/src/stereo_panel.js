import { STEREO_LIMITS, STEREO_MODE_LABELS, STEREO_MODES, StereoSettingsError } from './stereo_settings.js';

// The stereo settings panel: a button (or the 3 key) opens and closes it; a select picks
// the mode and three number fields the eye separation, the zero-parallax
// distance and the screen width. A value out of range is refused on the spot
// and the field says why; accepted changes apply at once and are stored.

export const STEREO_PANEL_KEY = 'Digit3'; // "3D"

const NUMBER_FIELDS = [
  ['eyeSeparation_m', 'stereo-eye'],
  ['zeroParallax_m', 'stereo-zero'],
  ['screenWidth_m', 'stereo-screen'],
];

function isTextEntry(target) {
  return target instanceof HTMLElement && (target.isContentEditable || ['INPUT', 'TEXTAREA'].includes(target.tagName));
}

export class StereoPanel {
  constructor(root, settings, keyTarget = window) {
    const pick = (id) => root.querySelector(`#${id}`);
    this.root = root;
    this.settings = settings;
    this.toggle = pick('stereo-toggle');
    this.modeLabel = pick('stereo-mode-label');
    this.form = pick('stereo-form');
    this.select = pick('stereo-mode');
    this.problem = pick('stereo-problem');
    this.fields = new Map(NUMBER_FIELDS.map(([name, id]) => [name, pick(id)]));

    for (const mode of STEREO_MODES) {
      const option = document.createElement('option');
      option.value = mode;
      option.textContent = STEREO_MODE_LABELS[mode];
      this.select.append(option);
    }
    for (const [name, input] of this.fields) {
      const [min, max] = STEREO_LIMITS[name];
      input.min = String(min);
      input.max = String(max);
      input.addEventListener('change', () => this.apply(name, input));
    }
    this.select.addEventListener('change', () => this.apply('mode', this.select));
    this.toggle.addEventListener('click', () => this.setOpen(this.form.hidden));
    this.form.addEventListener('submit', (event) => event.preventDefault());
    // Keys typed into the panel are for the panel: arrows in a field or the
    // select must not also drive the robot. Only keydown is kept from the
    // page; a keyup always gets through, so no drive key can stick.
    this.form.addEventListener('keydown', (event) => {
      event.stopPropagation();
      const shortcut = event.code === STEREO_PANEL_KEY && !isTextEntry(event.target);
      if (event.key === 'Escape' || shortcut) {
        event.preventDefault();
        this.setOpen(false);
        this.toggle.focus();
      }
    });
    keyTarget.addEventListener('keydown', (event) => this.onKey(event));
    settings.onChange(() => this.show());
    this.show();
    if (settings.urlProblem) this.say(settings.urlProblem);
  }

  get open() {
    return !this.form.hidden;
  }

  setOpen(open) {
    this.form.hidden = !open;
    this.toggle.setAttribute('aria-expanded', String(open));
    // Focus stays where it was: a drive key held while the panel opens must
    // not start turning the select.
  }

  onKey(event) {
    if (event.code !== STEREO_PANEL_KEY || event.repeat || event.ctrlKey || event.metaKey || event.altKey) return;
    if (isTextEntry(event.target)) return;
    event.preventDefault();
    this.setOpen(!this.open);
  }

  apply(name, control) {
    const value = name === 'mode' ? control.value : control.valueAsNumber;
    try {
      this.settings.set({ [name]: value });
      control.removeAttribute('aria-invalid');
      this.say(null);
    } catch (err) {
      if (!(err instanceof StereoSettingsError)) throw err;
      control.setAttribute('aria-invalid', 'true');
      this.say(err.message);
    }
  }

  say(message) {
    this.problem.hidden = !message;
    this.problem.textContent = message ?? '';
  }

  // Shows the active settings; a field the operator is correcting keeps
  // what they typed.
  show() {
    const values = this.settings.values;
    this.modeLabel.textContent = values.mode;
    this.root.dataset.mode = values.mode;
    this.select.value = values.mode;
    for (const [name, input] of this.fields) {
      if (input.getAttribute('aria-invalid') !== 'true') input.value = String(values[name]);
    }
  }
}
