// A driving-course study on a real leadtime-server and a simulated agent
// (thesis §3.6): before each run the robot must stand stopped at the
// course's start, "go" starts the run, and the run ends when the robot
// crosses the finish line; each run's outcome (course time, collisions,
// closest approach) is checked against the simulated robot's own recorded
// ground truth, and each block's system turns the obstacle force on or off.

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import WebSocket from 'ws';
import { frameProblem, undeclaredFields } from '../../web/src/frame_schema.js';
import { api, HANG_MS, operatorUrl, startStack, tempDir, waitFor } from '../lib/stack.mjs';
import { consentedSubject } from '../lib/subjects.mjs';
import { query } from '../lib/sqlite.mjs';

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// A 2 m course with a post beside it: driving straight passes the post with
// 0.7 − 0.1 − 0.25 (the robot's radius) = 0.35 m to spare.
const courseMap = `leadtime-map 1
room hall -1 -1.5  4 -1.5  4 1.5  -1 1.5
circle post 1.0 0.7 0.1
course short start 0 0 0 finish 2 -1.4 2 1.4
`;
const straightClearance = 0.7 - 0.1 - 0.25;

describe('running a driving-course study (server + simulated agent)', () => {
  let stack;
  let mapPath;

  before(async () => {
    mapPath = path.join(tempDir(), 'short-course.map');
    fs.writeFileSync(mapPath, courseMap);
    stack = await startStack({ agentArgs: ['--map', mapPath], serverArgs: ['--map', mapPath] });
  });

  after(async () => {
    await stack?.stop();
  });

  const protocol = () => ({
    format: 'leadtime-protocol 1', name: 'short-course', task: 'driving', course_map: mapPath, counterbalance: false,
    course_time_limit_s: 30,
    conditions: [
      { system: 'forces', practice_trials: 1, recorded_sets: 0, trials_per_set: 1 },
      { system: 'no_forces', practice_trials: 0, recorded_sets: 1, trials_per_set: 1 },
    ],
  });

  test('each run starts at the start, ends at the finish line, and its outcome is what the robot did', async () => {
    const study = (await api(stack.baseUrl, 'POST', '/api/studies', { name: 'course', protocol_definition: protocol() })).json;
    const subject = (await api(stack.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject('D1'))).json;
    const scheduled = (await api(stack.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: subject.id })).json;
    const live = (await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'course' })).json;
    await waitFor(async () => {
      const j = (await api(stack.baseUrl, 'GET', `/api/sessions/${live.id}`)).json;
      return j.link.state === 'up' && j.link.clock.synced && j.debug_ground_truth;
    }, HANG_MS, 'the link, the clocks and the ground truth');

    const ws = new WebSocket(operatorUrl(stack.wsUrl, live));
    let latest = null;
    let readySent = false;
    const trialStates = [];
    const unschemed = []; // frames docs/console-frames.schema.json does not take
    ws.on('message', (data) => {
      const f = JSON.parse(data.toString());
      const problem = frameProblem('', f) ?? undeclaredFields('', f).map((at) => `field '${at}' is not in the schema`)[0];
      if (problem) unschemed.push(problem);
      if (f.type !== 'state') return;
      latest = f;
      const t = f.trial;
      // The operator says ready once the run waits for it (no run starts before).
      if (t?.state === 'waiting_ready' && !readySent) {
        ws.send(JSON.stringify({ type: 'ready' }));
        readySent = true;
      }
      if (t && (trialStates.length === 0 || trialStates.at(-1).state !== t.state || trialStates.at(-1).number !== t.number)) trialStates.push(t);
    });
    await new Promise((resolve, reject) => { ws.once('open', resolve); ws.once('error', reject); });
    let seq = 0;
    // Operator input at 20 Hz until `until(frame)` holds (or, without `what`, for `ms`).
    const drive = async (speed, curvature, until, ms, what = null) => {
      const end = performance.now() + ms;
      while (performance.now() < end) {
        ws.send(JSON.stringify({ type: 'input', seq: ++seq, client_time_ms: performance.now(), speed_mps: speed, curvature_per_m: curvature, source: 'script' }));
        if (latest && until(latest)) return;
        await sleep(50);
      }
      if (what) throw new Error(`timed out driving until ${what}`);
    };
    const running = (n) => (f) => f.trial?.state === 'running' && f.trial.number === n;
    const runOver = (block) => (f) => f.trial?.state !== 'running' || f.trial.of !== block.of || f.trial.number !== block.number;

    // A wrong start is named: this server runs another map than the protocol's.
    const other = { ...protocol(), name: 'other-map', course_map: 'shared/data/maps/slalom.map' };
    const wrong = (await api(stack.baseUrl, 'POST', '/api/studies', { name: 'wrong map', protocol_definition: other })).json;
    const ws2 = (await api(stack.baseUrl, 'POST', `/api/studies/${wrong.id}/subjects`, consentedSubject('W1'))).json;
    const wrongSession = (await api(stack.baseUrl, 'POST', `/api/studies/${wrong.id}/sessions`, { subject_id: ws2.id })).json;
    const refused = await api(stack.baseUrl, 'POST', `/api/study-sessions/${wrongSession.id}/start`, { session_id: live.id });
    assert.equal(refused.status, 409);
    assert.match(refused.json.error, /the protocol's course map is shared\/data\/maps\/slalom\.map but the server runs .*short-course\.map/);

    assert.equal((await api(stack.baseUrl, 'POST', `/api/study-sessions/${scheduled.id}/start`, { session_id: live.id })).status, 200);
    await waitFor(() => latest?.trial?.state === 'home_required' || latest?.trial?.state === 'running', HANG_MS, 'the first trial');
    const forces = [];
    const truthAtGo = [];  // the site's clock when each run went
    // Run 1 (block 1, a practice run with the obstacle force) goes straight; run 2
    // (block 2, without it) hits the post on the way.
    for (const run of [1, 2]) {
      await waitFor(() => latest && running(1)(latest) && (run === 1 || forces.length === 1), HANG_MS, `run ${run} to go`);
      truthAtGo.push(latest.debug_ground_truth.measured_at_ns);
      forces.push((await api(stack.baseUrl, 'GET', `/api/sessions/${live.id}`)).json.haptics.obstacle_forces);
      const block = { number: 1, of: latest.trial.of };
      if (run === 2) {
        // Into the post on an arc, back out along it, then straight on.
        await drive(0.8, 0.8, () => false, 2500);
        await drive(-0.5, 0.8, (f) => Math.abs(f.robot.heading_rad) < 0.03, 8000, 'facing the finish again');
      }
      await drive(1.0, 0, runOver(block), 10000, `run ${run} to end`);
      // Back to the start, stopped.
      await drive(-1.0, 0, (f) => f.robot.x_m < 0.5, 10000, 'back at the start');
      await drive(0, 0, (f) => Math.abs(f.robot.speed_mps) < 0.01, 5000, 'stopped');
    }
    const done = await waitFor(async () => {
      const j = (await api(stack.baseUrl, 'GET', `/api/study-sessions/${scheduled.id}`)).json;
      return j.state === 'completed' ? j : null;
    }, HANG_MS, 'the study session to complete');
    ws.close();
    assert.deepEqual(unschemed, [], 'every frame of the run is one the console frames\' schema defines');
    assert.deepEqual(done.progress, { trials: 2, completed: 2 });
    // Block 1 ran with the obstacle force, block 2 without; the end restores it.
    assert.deepEqual(forces, [true, false]);
    assert.equal((await api(stack.baseUrl, 'GET', `/api/sessions/${live.id}`)).json.haptics.obstacle_forces, true);
    assert.ok(trialStates.some((t) => t.state === 'home_required' && t.message === 'drive to the start and stop there'),
      `the console was told where to go (${JSON.stringify(trialStates.slice(0, 3))})`);

    const trials = query(stack.dbPath, `SELECT t.id, b.system, t.number, t.state, t.outcome, t.started_at_ns, t.ended_at_ns FROM trials t JOIN blocks b ON b.id = t.block_id WHERE b.study_session_id = ${scheduled.id} ORDER BY b.position, t.number`);
    assert.deepEqual(trials.map((t) => [t.system, t.number, t.state]), [['forces', 1, 'completed'], ['no_forces', 1, 'completed']]);
    // The simulated robot's recorded path, on its own clock.
    const truth = query(stack.dbPath, `SELECT measured_at_ns AS t, x_m AS x, y_m AS y, collisions AS c FROM ground_truth WHERE session_id = ${live.id} ORDER BY measured_at_ns`);
    for (const [i, trial] of trials.entries()) {
      const o = JSON.parse(trial.outcome);
      assert.equal(o.completed, true, JSON.stringify(o));
      assert.equal(o.pose_source, 'ground_truth');
      // Where the robot stood at "go", where it had left that rest by 2 cm, and where
      // the recorded path crossed x = 2 forwards: interpolated between the recorded poses.
      let rest = 0;
      while (rest + 1 < truth.length && truth[rest + 1].t <= truthAtGo[i]) ++rest;
      const R = truth[rest];
      let k = rest + 1;
      while (k < truth.length && !(truth[k - 1].x < 2 && truth[k].x >= 2)) ++k;
      assert.ok(k < truth.length, `run ${i + 1} crosses the finish in the recording`);
      const f = (2 - truth[k - 1].x) / (truth[k].x - truth[k - 1].x);
      const crossed = truth[k - 1].t + f * (truth[k].t - truth[k - 1].t);
      let d = rest + 1;
      while (Math.hypot(truth[d].x - R.x, truth[d].y - R.y) <= 0.02) ++d;
      const d0 = Math.hypot(truth[d - 1].x - R.x, truth[d - 1].y - R.y);
      const d1 = Math.hypot(truth[d].x - R.x, truth[d].y - R.y);
      const left = truth[d - 1].t + ((0.02 - d0) / (d1 - d0)) * (truth[d].t - truth[d - 1].t);
      const courseTime = (crossed - left) / 1e9;
      assert.ok(Math.abs(courseTime - o.course_time_s) < 0.002, `run ${i + 1}: ${o.course_time_s} s reported, ${courseTime.toFixed(4)} s in the recording`);
      // The site's own collision count over the run.
      assert.equal(o.collisions, truth[k].c - R.c, `run ${i + 1} collisions`);
      if (i === 1) {
        assert.ok(o.collisions >= 1, `the arc into the post is a collision (${o.collisions})`);
        assert.ok(o.closest_m <= 0.005, `touching the post: closest ${o.closest_m} m`);
        assert.ok(o.course_time_s > 4, 'the detour took longer');
      } else {
        assert.equal(o.collisions, 0);
        // Straight along y ≈ 0 past the post.
        assert.ok(Math.abs(o.closest_m - (straightClearance - Math.abs(R.y))) < 0.02, `run ${i + 1}: closest ${o.closest_m} m`);
        // 1.98 m from 2 cm into a start from a standstill at up to 1 m/s and 1 m/s²: at least 2.3 s.
        assert.ok(o.course_time_s >= 2.25 && o.course_time_s < 4, `run ${i + 1}: ${o.course_time_s} s`);
        assert.ok(Math.abs(o.path_m - 2) < 0.1, `run ${i + 1}: path ${o.path_m} m`);
      }
      assert.equal(o.closest_to, 'post');
    }
    assert.equal((await api(stack.baseUrl, 'DELETE', `/api/sessions/${live.id}`)).status, 200);
  });
});
