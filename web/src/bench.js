import { Hud } from './hud.js';
import { SceneView } from './scene_view.js';
import { schemaCompileMs } from './frame_schema.js';
import { parseServerFrame } from './state_frame.js';
import { StateFeed } from './state_feed.js';
import { catchingBlock, FLIGHT_S } from './synthetic_throw.js';

// Benchmark of the console's per-frame JavaScript: synthetic state frames, as
// the server sends them (text, 60 Hz, arrival jitter), through the same code
// the console runs (parse, StateFeed: view state, HUD; SceneView.update:
// interpolation, robot, ghost, command arrow, trail, floor, camera), with the
// office scene from the server's GET /api/world. Timed: from the frame's
// text to the end of the scene update. Not timed: making the frame text and
// the render (GPU or, headless, SwiftShader). Result on window.benchResult
// and as one JSON console line. ?frames=N (2000), ?warmup=N (200),
// ?render=N (draw every Nth frame, 0: never), ?world=0 (no map),
// ?catching=1 (the server runs the catching room: every frame also carries a
// catching block — arm joints, the ball, a 40-sample trajectory with its
// funnel — from synthetic_throw.js, a new throw every 1.5 s).

const params = new URLSearchParams(location.search);
const FRAMES = Number(params.get('frames') ?? 2000);
const WARMUP = Number(params.get('warmup') ?? 200);
// Draw after every Nth frame (0: never). Drawing is not timed; it keeps the
// renderer's work between the timed updates, as in the console.
const RENDER_EVERY = Number(params.get('render') ?? 4);
const WITH_WORLD = params.get('world') !== '0';
const CATCHING = params.get('catching') === '1';
const THROW_PERIOD_S = 1.5;
const PERIOD_MS = 1000 / 60;
const NS_PER_MS = 1e6;

// A deterministic pseudo-random sequence (arrival jitter).
function random(seed) {
  let s = seed >>> 0;
  return () => {
    s = (s * 1664525 + 1013904223) >>> 0;
    return s / 2 ** 32;
  };
}

// The robot drives a figure of eight through the office at up to 1 m/s.
function pathPose(t_s) {
  const w = 0.25;
  const x = 3 + 2.2 * Math.sin(w * t_s);
  const y = 1.2 * Math.sin(2 * w * t_s);
  const dx = 2.2 * w * Math.cos(w * t_s);
  const dy = 2.4 * w * Math.cos(2 * w * t_s);
  const ddx = -2.2 * w * w * Math.sin(w * t_s);
  const ddy = -4.8 * w * w * Math.sin(2 * w * t_s);
  const speed = Math.hypot(dx, dy);
  const turn = (dx * ddy - dy * ddx) / (speed * speed);
  return { x, y, heading: Math.atan2(dy, dx), speed, turn, curvature: turn / speed };
}

const startNs = 1797064867631235000;

// The arm's joints swaying about home as it tracks a throw.
function armJoints(t_s) {
  return [0.3 * Math.sin(t_s), Math.PI / 2 - 0.2 * Math.sin(1.3 * t_s), Math.PI + 0.3 * Math.sin(0.9 * t_s), 0.1 * Math.sin(2 * t_s), 0.2 * Math.cos(t_s), 0];
}

function catchingAt(t_ms) {
  const t_s = t_ms / 1000;
  const throwNumber = Math.floor(t_s / THROW_PERIOD_S) + 1;
  const flight = t_s - (throwNumber - 1) * THROW_PERIOD_S - 0.2;
  return catchingBlock(Math.min(flight, FLIGHT_S + 0.1), { throwNumber, assisted: flight > 0.4, joints_rad: armJoints(t_s) });
}

// One state frame's text with every block a real server sends.
function frameText(i, t_ms) {
  const now = pathPose(t_ms / 1000);
  const then = pathPose((t_ms - 100) / 1000); // the measurement, τv behind
  const ns = startNs + Math.round(t_ms * NS_PER_MS);
  return JSON.stringify({
    ...(CATCHING ? { catching: catchingAt(t_ms), trial: { state: 'running', number: 3, of: 36 } } : {}),
    type: 'state', session_id: 1, seq: i + 1, server_time_ns: ns, state_source: 'predicted', virtual_delay_ms: 100,
    virtual_delay: { mode: 'fixed', ms: 100, target_ms: 100, one_way_p99_ms: 6.03 },
    robot: { x_m: now.x, y_m: now.y, heading_rad: now.heading, speed_mps: now.speed, turn_rate_radps: now.turn, predicted_for_ns: ns + 100 * NS_PER_MS },
    measured: { x_m: then.x, y_m: then.y, heading_rad: then.heading, speed_mps: then.speed, turn_rate_radps: then.turn, measured_at_ns: ns - 40 * NS_PER_MS },
    command: { mode: 'arc', speed_mps: now.speed, curvature_per_m: now.curvature, turn_rate_radps: now.turn },
    input: { live: true, source: 'keyboard', age_ms: 12 },
    link: {
      state: 'up', agent_restarts: 0, agent_unreachable: 0, clock: { offset_ms: 0.036, synced: true }, command_send_failures: 0,
      commands_sent: 6 * i, datagrams_received: 62 * i, last_odometry_age_ms: 47.6, late_command_rate: 0.001, localizations_received: i,
      loss_rate: 0.002, lost: 0, odometry_received: 20 * i, out_of_order: 0, reorder_rate: 0,
      rtt_ms: { jitter: 0.77, latest: 0.19, min: 0.15, p50: 0.18, p95: 12.06, p99: 12.06, samples: 17 },
      time_requests_sent: 17, watchdog_stop: false,
      datagrams_dropped: {
        bad_magic: 0, bad_payload_size: 0, bad_reserved: 0, bad_tag_size: 0, bad_version: 0, forged: 0, non_finite_value: 0, oversized: 0,
        replayed: 0, too_old: 0, no_handshake: 0, unbound: 0, wrong_nonce: 0, wrong_peer: 0, expired: 0, trailing_bytes: 0, truncated: 0, unknown_type: 0, unsigned: 0, wrong_session: 0,
      },
    },
    haptics: {
      bridge: null, bridges_attached: 0, environment_force_n: [0, 0, 0], handle_m: [0, 0, 0], rotate_mode: false, samples_dropped: 0,
      loop: {
        cycle_us: { max: 84.4, p50: 12.5, p99: 20.5 }, cycles: 1000 * i, overruns: 3, period_us: { max: 4953.9, p50: 1000.5, p99: 1170.5 },
        rate_hz: 995.76, realtime: true, running: true, target_rate_hz: 1000,
      },
    },
    debug_ground_truth: { collisions: Math.floor(i / 500), heading_rad: then.heading, measured_at_ns: ns, x_m: then.x, y_m: then.y },
    prediction_error: { rms_m: 0.012, samples: i },
  });
}

function percentile(sorted, p) {
  const rank = Math.min(sorted.length - 1, Math.max(0, Math.ceil(p * sorted.length) - 1));
  return sorted[rank];
}

async function loadWorld(view) {
  if (!WITH_WORLD) return null;
  const response = await fetch('/api/world');
  if (!response.ok) throw new Error(`GET /api/world → ${response.status}: start the server with --map shared/data/maps/office.map (or catching.map)`);
  const world = await response.json();
  const { scene } = parseServerFrame(JSON.stringify({ ...world, type: 'scene' }));
  view.setWorld(scene);
  return scene;
}

async function run() {
  const view = new SceneView(document.getElementById('view'));
  const hud = new Hud(document.getElementById('hud'));
  const feed = new StateFeed({ view, hud, hudPeriodMs: 100 });
  const scene = await loadWorld(view);
  const jitter = random(7);
  const times = new Float64Array(FRAMES);
  const total = WARMUP + FRAMES;
  let i = 0;
  // One display frame: a state frame arrives (0-4 ms late against its send
  // time) and the scene is updated for a display time 8 ms after it.
  const step = () => {
    const t = i * PERIOD_MS;
    const text = frameText(i, t);
    const start = performance.now();
    const frame = parseServerFrame(text);
    feed.accept(frame.state, t + 4 * jitter());
    view.update(t + 8);
    const elapsed = performance.now() - start;
    if (i >= WARMUP) times[i - WARMUP] = elapsed;
    i += 1;
  };
  let renderMs = 0;
  let renders = 0;
  if (RENDER_EVERY > 0) {
    // As the console does, drawing happens only in the renderer's animation
    // loop: each callback runs RENDER_EVERY display frames and draws the last.
    await new Promise((resolve) => {
      view.renderer.setAnimationLoop(() => {
        for (let k = 0; k < RENDER_EVERY && i < total; k += 1) step();
        const r0 = performance.now();
        view.output.render(view.scene, view.camera);
        renderMs += performance.now() - r0;
        renders += 1;
        if (i >= total) {
          view.renderer.setAnimationLoop(null);
          resolve();
        }
      });
    });
  } else {
    while (i < total) {
      for (let k = 0; k < 50 && i < total; k += 1) step();
      await new Promise((resolve) => setTimeout(resolve, 0));
    }
  }
  const sorted = Array.from(times).sort((a, b) => a - b);
  const mean = sorted.reduce((a, b) => a + b, 0) / sorted.length;
  const result = {
    bench: 'console_frame_js',
    frames: FRAMES,
    warmup: WARMUP,
    world: scene ? scene.source : null,
    world_entities: scene ? scene.entities.length : 0,
    catching: CATCHING,
    catching_cues: { ...feed.cues },
    render_every: RENDER_EVERY,
    renders,
    // performance.now() is coarsened to 100 µs unless the page is cross-origin isolated (5 µs).
    timer_isolated: globalThis.crossOriginIsolated === true,
    median_ms: percentile(sorted, 0.5),
    p99_ms: percentile(sorted, 0.99),
    max_ms: sorted[sorted.length - 1],
    mean_ms: mean,
    // Compiling docs/console-frames.schema.json once, as the page loads.
    schema_compile_ms: schemaCompileMs,
    render_call_mean_ms: renders ? renderMs / renders : null, // the JavaScript side of render() only
    collision_cues: feed.collisionCues,
    // The slowest frames: index (after warm-up) and time, to tell a pattern from noise.
    slowest: Array.from(times, (ms, index) => ({ index, ms })).sort((a, b) => b.ms - a.ms).slice(0, 12)
      .map(({ index, ms }) => [index, Number(ms.toFixed(3))]),
    user_agent: navigator.userAgent,
  };
  window.benchResult = result;
  document.getElementById('bench-result').textContent = `median ${result.median_ms.toFixed(3)} ms, p99 ${result.p99_ms.toFixed(3)} ms`;
  console.log(JSON.stringify(result));
}

run().catch((err) => {
  window.benchResult = { error: err.message };
  console.error(err);
});
