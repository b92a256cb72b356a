// The server refuses bad flags, config and migrations at start: it exits
// non-zero and names what is wrong.

import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { describe, test } from 'node:test';
import { agentBinary, HANG_MS, makeKey, repoRoot, serverBinary } from '../lib/stack.mjs';

function run(binary, args) {
  const r = spawnSync(binary, args, { encoding: 'utf8', timeout: HANG_MS });
  return { code: r.status, out: r.stdout + r.stderr };
}

describe('start-up validation', () => {
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'leadtime-startup-'));
  const db = path.join(tmp, 'x.db');
  const key = makeKey(tmp);
  // Every run below has a good key unless the test is about the key.
  const withKey = (args) => ['--link-key', key, ...args];

  test('bad flags are named', () => {
    for (const [args, pattern] of [
      [['--http-port', 'abc'], /--http-port/],
      [['--http-port', '70000'], /--http-port/],
      [['--agent', 'robot:7100', '--db', db], /--agent 'robot:7100'.*numeric/],
      [['--agent', '127.0.0.1:0', '--db', db], /--agent.*port/],
      [['--no-such-flag'], /--no-such-flag/],
      [['--config', path.join(tmp, 'missing.json')], /missing\.json/],
      [['--db', ':memory:', '--http-port', '0'], /':memory:' must be a file/],
    ]) {
      const r = run(serverBinary, withKey(args));
      assert.equal(r.code, 2, `${args.join(' ')}: exit ${r.code}`);
      assert.match(r.out, pattern, r.out);
    }
    const agent = run(agentBinary, withKey(['--listen', 'nowhere']));
    assert.equal(agent.code, 2);
    assert.match(agent.out, /--listen 'nowhere'/);
  });

  test('a missing, unreadable or short link key stops both programs naming the file', () => {
    const short = path.join(tmp, 'short.key');
    fs.writeFileSync(short, Buffer.alloc(31, 1));
    for (const binary of [serverBinary, agentBinary]) {
      const none = run(binary, ['--db', db, '--http-port', '0'].slice(binary === agentBinary ? 4 : 0));
      assert.equal(none.code, 2);
      assert.match(none.out, /link.key/i);
      const missing = run(binary, ['--link-key', path.join(tmp, 'absent.key')]);
      assert.equal(missing.code, 2);
      assert.match(missing.out, /absent\.key/);
      const tooShort = run(binary, ['--link-key', short, ...(binary === serverBinary ? ['--db', db] : [])]);
      assert.equal(tooShort.code, 2);
      assert.match(tooShort.out, /short\.key': 31 bytes, at least 32 needed/);
      const folder = run(binary, ['--link-key', tmp, ...(binary === serverBinary ? ['--db', db] : [])]);
      assert.equal(folder.code, 2);
      assert.match(folder.out, new RegExp(`link key '${tmp}'`));
    }
  });

  test('impossible link emulation is refused naming the field', () => {
    for (const binary of [serverBinary, agentBinary]) {
      const r = run(binary, withKey(['--link-emulation', 'delay=-5ms', ...(binary === serverBinary ? ['--db', db] : [])]));
      assert.equal(r.code, 2, r.out);
      assert.match(r.out, /'delay'/);
      const loss = run(binary, withKey(['--link-emulation', 'loss=1.5', ...(binary === serverBinary ? ['--db', db] : [])]));
      assert.equal(loss.code, 2, loss.out);
      assert.match(loss.out, /'loss'/);
    }
    const config = path.join(tmp, 'emulation.json');
    fs.writeFileSync(config, JSON.stringify({ link_emulation: { to_agent: 'lan', from_agent: { loss: 2 } } }));
    const r = run(serverBinary, withKey(['--config', config, '--db', db]));
    assert.equal(r.code, 2, r.out);
    assert.match(r.out, /link_emulation\.from_agent: .*'loss'/);
  });

  test('a bad config file names the file and the field', () => {
    const config = path.join(tmp, 'bad.json');
    fs.writeFileSync(config, JSON.stringify({ http_port: 'eighty' }));
    const r = run(serverBinary, withKey(['--config', config, '--db', db]));
    assert.equal(r.code, 2);
    assert.match(r.out, /bad\.json.*field 'http_port' must be a whole number/);
    fs.writeFileSync(config, JSON.stringify({ robot: { max_speed_mps: 1, wheels: 4 } }));
    assert.match(run(serverBinary, withKey(['--config', config, '--db', db])).out, /robot: unknown field 'wheels'/);
  });

  test('a failing migration stops the server naming the file, and rolls back', () => {
    const migrations = path.join(tmp, 'migrations');
    fs.mkdirSync(migrations);
    fs.copyFileSync(path.join(repoRoot, 'migrations', '0001_initial.sql'), path.join(migrations, '0001_initial.sql'));
    fs.writeFileSync(path.join(migrations, '0002_broken.sql'), 'CREATE TABLE half (x INTEGER);\nALTER TABLE nowhere ADD COLUMN y;\n');
    const brokenDb = path.join(tmp, 'broken.db');
    const r = run(serverBinary, withKey(['--migrations', migrations, '--db', brokenDb, '--http-port', '0']));
    assert.equal(r.code, 2, r.out);
    assert.match(r.out, /0002_broken\.sql/);
    assert.match(r.out, /nowhere/);
    const tables = spawnSync('sqlite3', [brokenDb, "SELECT name FROM sqlite_master WHERE type='table' ORDER BY name"], { encoding: 'utf8' }).stdout;
    assert.match(tables, /sessions/);
    assert.doesNotMatch(tables, /half/);
    const version = spawnSync('sqlite3', [brokenDb, 'SELECT MAX(version) FROM schema_version'], { encoding: 'utf8' }).stdout.trim();
    assert.equal(version, '1');
  });

  test('a port already taken is named', async () => {
    const net = await import('node:net');
    const blocker = net.createServer();
    await new Promise((r) => blocker.listen(0, '127.0.0.1', r));
    const { port } = blocker.address();
    const r = run(serverBinary, withKey(['--http-port', String(port), '--db', db]));
    blocker.close();
    assert.equal(r.code, 2);
    assert.match(r.out, new RegExp(`cannot listen on http 127\\.0\\.0\\.1:${port}`));
  });
});
