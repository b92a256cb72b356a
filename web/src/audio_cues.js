// Short sounds through Web Audio: a thud when the robot hits something, a
// "go" cue when a throw (or a trial) starts, and a bell when the ball is caught. Muting is the
// operator's choice and is remembered in localStorage. Browsers let a page
// make sound only after a user gesture, so the AudioContext is created on the
// first pointer or key press, never before; a cue asked for earlier is
// counted as unplayable, not queued (a late collision sound would mislead).

export const MUTE_STORAGE_KEY = 'leadtime.audio.muted';

// localStorage, or a stand-in when the browser refuses it.
export function safeStorage(storage = globalThis.localStorage) {
  const memory = new Map();
  return {
    getItem(key) {
      try {
        return storage ? storage.getItem(key) : (memory.get(key) ?? null);
      } catch {
        return memory.get(key) ?? null;
      }
    },
    setItem(key, value) {
      memory.set(key, String(value));
      try {
        storage?.setItem(key, String(value));
      } catch {
        // private mode or full: remembered for this page only
      }
    },
  };
}

function defaultContext() {
  const Context = globalThis.AudioContext ?? globalThis.webkitAudioContext;
  return Context ? new Context() : null;
}

const GESTURES = ['pointerdown', 'keydown', 'touchstart'];

export class AudioCues {
  constructor({ storage = safeStorage(), gestureTarget = globalThis.window, createContext = defaultContext } = {}) {
    this.storage = storage;
    this.createContext = createContext;
    this.context = null;
    this.muted = storage.getItem(MUTE_STORAGE_KEY) === 'true';
    this.listeners = [];
    // Counts per cue: played, suppressed (muted), unplayable (no gesture yet).
    this.counts = Object.fromEntries(['collision', 'go', 'catch'].map((cue) => [cue, { played: 0, muted: 0, unplayable: 0 }]));
    this.onGesture = () => this.unlock();
    for (const type of GESTURES) gestureTarget?.addEventListener(type, this.onGesture, { capture: true, passive: true });
    this.gestureTarget = gestureTarget;
  }

  onChange(listener) {
    this.listeners.push(listener);
  }

  setMuted(muted) {
    if (muted === this.muted) return;
    this.muted = muted;
    this.storage.setItem(MUTE_STORAGE_KEY, String(muted));
    for (const listener of this.listeners) listener(muted);
  }

  toggleMuted() {
    this.setMuted(!this.muted);
    return this.muted;
  }

  // Called from a user gesture: makes (or resumes) the AudioContext.
  unlock() {
    if (!this.context) {
      try {
        this.context = this.createContext();
      } catch {
        this.context = null;
      }
      if (!this.context) return;
      for (const type of GESTURES) this.gestureTarget?.removeEventListener(type, this.onGesture, { capture: true });
    }
    if (this.context.state === 'suspended') this.context.resume().catch(() => {});
  }

  get contextState() {
    return this.context ? this.context.state : 'none';
  }

  collision() {
    return this.play('collision');
  }

  go() {
    return this.play('go');
  }

  caught() {
    return this.play('catch');
  }

  // Returns whether the cue was handed to the audio device.
  play(cue) {
    const count = this.counts[cue];
    if (this.muted) {
      count.muted += 1;
      return false;
    }
    if (!this.context || this.context.state === 'closed') {
      count.unplayable += 1;
      return false;
    }
    if (cue === 'collision') this.thud();
    else if (cue === 'go') this.chime([[660, 0], [990, 0.16]]);
    else this.chime([[1320, 0], [1760, 0.08], [2640, 0.16]]);
    count.played += 1;
    return true;
  }

  // A low thud with a short noise knock on top, about 0.2 s.
  thud() {
    const ctx = this.context;
    const t = ctx.currentTime;
    const osc = ctx.createOscillator();
    const gain = ctx.createGain();
    osc.type = 'triangle';
    osc.frequency.setValueAtTime(150, t);
    osc.frequency.exponentialRampToValueAtTime(55, t + 0.18);
    gain.gain.setValueAtTime(0.0001, t);
    gain.gain.exponentialRampToValueAtTime(0.6, t + 0.01);
    gain.gain.exponentialRampToValueAtTime(0.0001, t + 0.22);
    osc.connect(gain).connect(ctx.destination);
    osc.start(t);
    osc.stop(t + 0.24);

    const samples = Math.floor(ctx.sampleRate * 0.05);
    const buffer = ctx.createBuffer(1, samples, ctx.sampleRate);
    const data = buffer.getChannelData(0);
    for (let i = 0; i < samples; i += 1) data[i] = (Math.random() * 2 - 1) * (1 - i / samples);
    const noise = ctx.createBufferSource();
    const noiseGain = ctx.createGain();
    noise.buffer = buffer;
    noiseGain.gain.setValueAtTime(0.25, t);
    noise.connect(noiseGain).connect(ctx.destination);
    noise.start(t);
  }

  // Rising beeps, [frequency Hz, start s] each: two for "go", three
  // quicker, higher ones for a catch.
  chime(notes) {
    const ctx = this.context;
    const t = ctx.currentTime;
    notes.forEach(([frequency, at]) => {
      const osc = ctx.createOscillator();
      const gain = ctx.createGain();
      osc.type = 'sine';
      osc.frequency.setValueAtTime(frequency, t + at);
      gain.gain.setValueAtTime(0.0001, t + at);
      gain.gain.exponentialRampToValueAtTime(0.35, t + at + 0.015);
      gain.gain.exponentialRampToValueAtTime(0.0001, t + at + 0.13);
      osc.connect(gain).connect(ctx.destination);
      osc.start(t + at);
      osc.stop(t + at + 0.15);
    });
  }
}
