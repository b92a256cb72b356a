import { angleDifference } from './frames.js';

// The robot pose to draw at display rate from state frames that come at the
// stream rate (60 Hz) with jitter. Each frame's pose belongs to the server's
// clock (server_time_ns, the instant the server computed the prediction for
// predicted_for_ns = server_time + τv; predicted_for_ns alone from servers
// that send no server time). Local time maps onto that clock by the fastest
// recent arrival, so a frame delayed by jitter never pulls the picture back.
//
// The display clock runs one frame period plus a jitter allowance behind the
// fastest arrival, so the next frame is normally there: the drawn pose is
// interpolated between the two frames around it. When the next frame is
// later than that, the newest one is carried along its own speed and turn
// rate for at most one frame period, and then held. The price is that delay
// (about 17-33 ms at 60 Hz) on top of the stream's own; playoutMs says how
// much it is now.

const MAX_FRAMES = 8;
const DEFAULT_PERIOD_MS = 1000 / 60;
const MIN_PERIOD_MS = 4;
const MAX_PERIOD_MS = 100;
const PERIOD_GAIN = 0.05; // EMA of the frame spacing
const JITTER_GAIN = 0.05; // EMA of how late frames arrive against the fastest
const OFFSET_WINDOW_MS = 2000; // the fastest arrival is looked for over this long
const OFFSET_BUCKETS = 4;
const OFFSET_SLEW = 0.1; // the display clock runs 0.9-1.1x while it re-aligns
const RESET_GAP_MS = 2000; // a stream gap this long starts afresh

// Stamps are integer nanoseconds that exceed 2^53, as numbers or strings;
// relative milliseconds keep sub-microsecond resolution.
function stampMs(value, baseNs) {
  return (Number(value) - baseNs) / 1e6;
}

export class PoseInterpolator {
  constructor() {
    this.frames = []; // { seq, stampMs, x_m, y_m, heading_rad, speed_mps, turn_rate_radps }, oldest first
    this.reset();
  }

  reset() {
    this.frames.length = 0;
    this.baseNs = null;
    this.sessionId = null;
    this.offsetMs = null; // display clock = local time + offset
    this.buckets = [];
    this.periodMs = DEFAULT_PERIOD_MS;
    this.jitterMs = DEFAULT_PERIOD_MS / 4; // until arrivals tell
    this.lastSampleAt = null;
    this.resets = (this.resets ?? -1) + 1;
  }

  // How far the display clock runs behind the fastest arrival.
  get playoutMs() {
    return this.periodMs + Math.min(this.periodMs, 2 * this.jitterMs);
  }

  // A state frame that arrived at local time arrivalMs (performance.now()).
  push(state, arrivalMs) {
    const { robot } = state;
    const raw = state.server_time_ns ?? robot.predicted_for_ns;
    if (this.sessionId !== null && state.session_id !== this.sessionId) this.reset();
    if (this.baseNs === null) this.baseNs = raw === undefined ? 0 : Number(raw);
    let stamp = raw === undefined ? arrivalMs : stampMs(raw, this.baseNs);
    const newest = this.frames[this.frames.length - 1];
    if (newest) {
      if (state.seq === newest.seq && stamp === newest.stampMs) return; // the same frame again
      if (state.seq < newest.seq || stamp <= newest.stampMs || stamp - newest.stampMs > RESET_GAP_MS) {
        // A restarted stream (sequence or clock back, or a long gap) starts afresh.
        this.reset();
        this.baseNs = raw === undefined ? 0 : Number(raw);
        stamp = raw === undefined ? arrivalMs : 0;
      }
    }
    this.sessionId = state.session_id;
    const previous = this.frames[this.frames.length - 1];
    if (previous) {
      const spacing = Math.min(MAX_PERIOD_MS, Math.max(MIN_PERIOD_MS, stamp - previous.stampMs));
      this.periodMs += PERIOD_GAIN * (spacing - this.periodMs);
    }
    const frame = this.frames.length === MAX_FRAMES ? this.frames.shift() : {};
    frame.seq = state.seq;
    frame.stampMs = stamp;
    frame.x_m = robot.x_m;
    frame.y_m = robot.y_m;
    frame.heading_rad = robot.heading_rad;
    frame.speed_mps = robot.speed_mps;
    frame.turn_rate_radps = robot.turn_rate_radps;
    this.frames.push(frame);
    this.observeArrival(stamp - arrivalMs, arrivalMs);
  }

  // sample = stamp - arrival: largest for the fastest frame.
  observeArrival(sample, arrivalMs) {
    const span = OFFSET_WINDOW_MS / OFFSET_BUCKETS;
    const slot = Math.floor(arrivalMs / span);
    const last = this.buckets[this.buckets.length - 1];
    if (last && last.slot === slot) last.max = Math.max(last.max, sample);
    else {
      this.buckets.push({ slot, max: sample });
      while (this.buckets.length > OFFSET_BUCKETS) this.buckets.shift();
    }
    if (this.offsetMs === null) this.offsetMs = sample;
    const lateness = this.targetOffset() - sample;
    this.jitterMs += JITTER_GAIN * (Math.max(0, lateness) - this.jitterMs);
  }

  targetOffset() {
    let best = -Infinity;
    for (const b of this.buckets) if (b.max > best) best = b.max;
    return best;
  }

  // The pose to draw at local time nowMs, written into out:
  // { x_m, y_m, heading_rad, speed_mps, turn_rate_radps, mode, stampMs,
  //   displayNs, fromSeq, toSeq, fraction, extrapolatedMs }.
  // mode is 'none' before any frame, else 'interpolated', 'extrapolated' or 'held'.
  sample(nowMs, out) {
    const frames = this.frames;
    if (frames.length === 0) {
      out.mode = 'none';
      return out;
    }
    // Re-align the display clock with the fastest arrival, smoothly.
    const dt = this.lastSampleAt === null ? 0 : Math.max(0, nowMs - this.lastSampleAt);
    this.lastSampleAt = nowMs;
    const step = this.targetOffset() - this.offsetMs;
    const limit = OFFSET_SLEW * dt;
    this.offsetMs += Math.max(-limit, Math.min(limit, step));

    const at = nowMs + this.offsetMs - this.playoutMs;
    out.stampMs = at;
    out.displayNs = this.baseNs + at * 1e6; // on the frames' clock (server_time_ns)
    const oldest = frames[0];
    if (at <= oldest.stampMs) return this.copy(oldest, out, 'held', oldest.seq, oldest.seq, 0);
    for (let i = frames.length - 1; i > 0; i -= 1) {
      const a = frames[i - 1];
      const b = frames[i];
      if (at >= a.stampMs && at <= b.stampMs) {
        const f = (at - a.stampMs) / (b.stampMs - a.stampMs);
        out.x_m = a.x_m + f * (b.x_m - a.x_m);
        out.y_m = a.y_m + f * (b.y_m - a.y_m);
        out.heading_rad = a.heading_rad + f * angleDifference(b.heading_rad, a.heading_rad);
        out.speed_mps = a.speed_mps + f * (b.speed_mps - a.speed_mps);
        out.turn_rate_radps = a.turn_rate_radps + f * (b.turn_rate_radps - a.turn_rate_radps);
        out.mode = 'interpolated';
        out.fromSeq = a.seq;
        out.toSeq = b.seq;
        out.fraction = f;
        out.extrapolatedMs = 0;
        return out;
      }
    }
    // Past the newest frame: carry it along its own motion, one period at most.
    const newest = frames[frames.length - 1];
    const ahead = at - newest.stampMs;
    const capped = Math.min(ahead, this.periodMs);
    const t = capped / 1000;
    const v = newest.speed_mps;
    const w = newest.turn_rate_radps;
    const h = newest.heading_rad;
    if (Math.abs(w) < 1e-6) {
      out.x_m = newest.x_m + v * t * Math.cos(h);
      out.y_m = newest.y_m + v * t * Math.sin(h);
    } else {
      out.x_m = newest.x_m + (v / w) * (Math.sin(h + w * t) - Math.sin(h));
      out.y_m = newest.y_m + (v / w) * (Math.cos(h) - Math.cos(h + w * t));
    }
    out.heading_rad = h + w * t;
    out.speed_mps = v;
    out.turn_rate_radps = w;
    out.mode = ahead > this.periodMs ? 'held' : 'extrapolated';
    out.fromSeq = newest.seq;
    out.toSeq = newest.seq;
    out.fraction = 0;
    out.extrapolatedMs = capped;
    return out;
  }

  copy(frame, out, mode, fromSeq, toSeq, fraction) {
    out.x_m = frame.x_m;
    out.y_m = frame.y_m;
    out.heading_rad = frame.heading_rad;
    out.speed_mps = frame.speed_mps;
    out.turn_rate_radps = frame.turn_rate_radps;
    out.mode = mode;
    out.fromSeq = fromSeq;
    out.toSeq = toSeq;
    out.fraction = fraction;
    out.extrapolatedMs = 0;
    return out;
  }
}
