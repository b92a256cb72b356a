// The replay bar (?replay=TRIAL or ?replay_session=N): play/pause, speed
// (0.1×–4×), and a position slider to seek, steering the server's replay
// socket with {"type":"replay", ...} messages (docs/console-frames.md).

export const REPLAY_SPEEDS = Object.freeze([0.1, 0.25, 0.5, 1, 2, 4]);

// Which recording the page's query names: {kind: 'trials'|'sessions', id}, or null.
export function replayTarget(search) {
  const params = new URLSearchParams(search);
  for (const [name, kind] of [['replay', 'trials'], ['replay_session', 'sessions']]) {
    const value = params.get(name);
    if (value === null) continue;
    if (!/^[1-9]\d*$/.test(value)) throw new Error(`?${name}=${value} is not a ${kind === 'trials' ? 'trial' : 'session'} number`);
    return { kind, id: Number(value) };
  }
  return null;
}

export function formatPosition(position, duration) {
  return `${position.toFixed(1)} / ${duration.toFixed(1)} s`;
}

export class ReplayControls {
  // root: the panel; send(message): to the replay socket.
  constructor(root, send) {
    this.root = root;
    this.send = send;
    this.play = root.querySelector('#replay-play');
    this.speed = root.querySelector('#replay-speed');
    this.slider = root.querySelector('#replay-position');
    this.label = root.querySelector('#replay-time');
    this.title = root.querySelector('#replay-title');
    this.seeking = false;
    this.paused = false;
    for (const s of REPLAY_SPEEDS) {
      const option = document.createElement('option');
      option.value = String(s);
      option.textContent = `${s}×`;
      if (s === 1) option.selected = true;
      this.speed.append(option);
    }
    this.play.addEventListener('click', () => this.send({ type: 'replay', paused: !this.paused }));
    this.speed.addEventListener('change', () => this.send({ type: 'replay', speed: Number(this.speed.value) }));
    this.slider.addEventListener('input', () => { this.seeking = true; });
    this.slider.addEventListener('change', () => {
      this.seeking = false;
      this.send({ type: 'replay', seek_s: Number(this.slider.value) });
    });
  }

  show(title) {
    this.root.hidden = false;
    this.title.textContent = title;
  }

  // From each state frame's `replay` block.
  update(replay) {
    this.paused = replay.paused;
    this.play.textContent = replay.paused ? 'play' : 'pause';
    this.slider.max = String(replay.duration_s);
    if (!this.seeking) this.slider.value = String(replay.position_s);
    this.label.textContent = formatPosition(replay.position_s, replay.duration_s);
    if (document.activeElement !== this.speed) this.speed.value = String(replay.speed);
  }
}
