// The operator's stereo settings: the display mode and the three numbers that
// set the stereo geometry (stereo_rig.js). Kept in localStorage for now; they
// belong to the subject and will be stored with the subject later.
// `?stereo=<mode>` in the page's URL picks the mode for this page without
// changing what is stored (the tests use it).

export const STEREO_MODES = Object.freeze(['mono', 'anaglyph', 'side-by-side', 'cross-eyed', 'top-bottom']);

export const STEREO_MODE_LABELS = Object.freeze({
  mono: 'mono',
  anaglyph: 'anaglyph red–cyan (Dubois)',
  'side-by-side': 'side by side, parallel',
  'cross-eyed': 'side by side, cross-eyed',
  'top-bottom': 'top–bottom, left eye on top',
});

export const STEREO_DEFAULTS = Object.freeze({
  mode: 'mono',
  eyeSeparation_m: 0.064, // a typical adult interpupillary distance
  zeroParallax_m: 3, // about where the robot stands in front of the chase camera
  screenWidth_m: 0.5, // a 22-24 inch monitor
});

// Accepted ranges [min, max] of the numbers.
export const STEREO_LIMITS = Object.freeze({
  eyeSeparation_m: Object.freeze([0.01, 0.1]),
  zeroParallax_m: Object.freeze([0.2, 50]), // beyond the camera's near plane (0.05 m)
  screenWidth_m: Object.freeze([0.05, 20]), // a phone to a projection wall
});

const NUMBER_NAMES = Object.freeze({
  eyeSeparation_m: 'eye separation',
  zeroParallax_m: 'zero-parallax distance',
  screenWidth_m: 'screen width',
});

export const STORAGE_KEY = 'leadtime.stereo';

export class StereoSettingsError extends Error {
  constructor(message) {
    super(message);
    this.name = 'StereoSettingsError';
  }
}

// The page's localStorage, or null where the browser refuses it (a sandboxed
// frame, disabled storage): the settings then last as long as the page.
export function pageStorage() {
  try {
    return window.localStorage;
  } catch {
    return null;
  }
}

function checkNumber(name, value) {
  const [min, max] = STEREO_LIMITS[name];
  if (typeof value !== 'number' || !Number.isFinite(value) || value < min || value > max) {
    throw new StereoSettingsError(`${NUMBER_NAMES[name]} must be a number from ${min} to ${max} m, not ${JSON.stringify(value)}`);
  }
  return value;
}

function checkMode(mode) {
  if (!STEREO_MODES.includes(mode)) {
    throw new StereoSettingsError(`stereo mode must be one of ${STEREO_MODES.join(', ')}, not ${JSON.stringify(mode)}`);
  }
  return mode;
}

// Checks a partial settings object; returns the checked copy or throws.
export function checkStereoSettings(changes) {
  const checked = {};
  for (const [name, value] of Object.entries(changes)) {
    if (name === 'mode') checked.mode = checkMode(value);
    else if (name in STEREO_LIMITS) checked[name] = checkNumber(name, value);
    else throw new StereoSettingsError(`unknown stereo setting ${JSON.stringify(name)}`);
  }
  return checked;
}

// Whatever of the stored settings is still valid; the rest stays at the defaults.
function readStored(storage) {
  let raw = null;
  try {
    raw = storage?.getItem(STORAGE_KEY) ?? null;
  } catch {
    return {};
  }
  if (raw === null) return {};
  let stored;
  try {
    stored = JSON.parse(raw);
  } catch {
    return {};
  }
  if (!stored || typeof stored !== 'object') return {};
  const valid = {};
  for (const name of Object.keys(STEREO_DEFAULTS)) {
    if (!(name in stored)) continue;
    try {
      Object.assign(valid, checkStereoSettings({ [name]: stored[name] }));
    } catch {
      // An old or hand-edited value is dropped, not fatal.
    }
  }
  return valid;
}

export class StereoSettings {
  // storage: a Web Storage (or null); search: the page's query string.
  constructor({ storage = null, search = '' } = {}) {
    this.storage = storage;
    this.listeners = [];
    this.stored = { ...STEREO_DEFAULTS, ...readStored(storage) };
    this.current = { ...this.stored };
    this.urlProblem = null;
    const wanted = new URLSearchParams(search).get('stereo');
    if (wanted !== null) {
      if (STEREO_MODES.includes(wanted)) this.current.mode = wanted;
      else this.urlProblem = `?stereo=${wanted} is not a stereo mode (${STEREO_MODES.join(', ')})`;
    }
    this.snapshot = Object.freeze({ ...this.current });
  }

  // The active settings, frozen: {mode, eyeSeparation_m, zeroParallax_m, screenWidth_m}.
  get values() {
    return this.snapshot;
  }

  // Applies and stores a partial change; throws StereoSettingsError, changing
  // nothing, if any value is out of range.
  set(changes) {
    const checked = checkStereoSettings(changes);
    Object.assign(this.current, checked);
    Object.assign(this.stored, checked);
    this.snapshot = Object.freeze({ ...this.current });
    try {
      this.storage?.setItem(STORAGE_KEY, JSON.stringify(this.stored));
    } catch {
      // Storage full or disabled: the settings still hold for this page.
    }
    for (const listener of this.listeners) listener(this.snapshot);
    return this.snapshot;
  }

  // A study subject's own settings (state.trial.subject.stereo: millimetres
  // of eye separation, metres, a mode), for this page only: the stored
  // settings stay the console's. 'xr' (a headset) is not a screen mode and
  // is left to the headset button. Throws StereoSettingsError like set().
  useSubjectSettings(stereo) {
    const changes = {};
    if (stereo.eye_separation_mm !== undefined) changes.eyeSeparation_m = stereo.eye_separation_mm / 1000;
    if (stereo.zero_parallax_m !== undefined) changes.zeroParallax_m = stereo.zero_parallax_m;
    if (stereo.screen_width_m !== undefined) changes.screenWidth_m = stereo.screen_width_m;
    if (stereo.mode !== undefined && stereo.mode !== 'xr') changes.mode = stereo.mode;
    const checked = checkStereoSettings(changes);
    Object.assign(this.current, checked);
    this.snapshot = Object.freeze({ ...this.current });
    for (const listener of this.listeners) listener(this.snapshot);
    return this.snapshot;
  }

  onChange(listener) {
    this.listeners.push(listener);
  }
}
