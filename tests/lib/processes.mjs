// Child processes for the browser tests: the agent and server binaries, with
// their output captured so a failure can show what they said.

import { spawn } from 'node:child_process';
import dgram from 'node:dgram';
import fs from 'node:fs';
import net from 'node:net';

const OUTPUT_LIMIT = 20000; // characters of each stream kept for failure messages

export function requireExecutable(file, what) {
  try {
    fs.accessSync(file, fs.constants.X_OK);
  } catch {
    throw new Error(`${what} not found or not executable at ${file} (build it, or set LEADTIME_BUILD_DIR)`);
  }
  return file;
}

// A UDP port nobody uses right now: bind to port 0 and read what the kernel gave.
export async function freeUdpPort(host = '127.0.0.1') {
  const socket = dgram.createSocket('udp4');
  await new Promise((resolve, reject) => {
    socket.once('error', reject);
    socket.bind(0, host, resolve);
  });
  const { port } = socket.address();
  await new Promise((resolve) => socket.close(resolve));
  return port;
}

// A TCP port nobody listens on right now, the same way.
export async function freeTcpPort(host = '127.0.0.1') {
  const server = net.createServer();
  await new Promise((resolve, reject) => {
    server.once('error', reject);
    server.listen(0, host, resolve);
  });
  const { port } = server.address();
  await new Promise((resolve) => server.close(resolve));
  return port;
}

export class ChildProcess {
  constructor(name, file, args, options = {}) {
    this.name = name;
    this.stdout = '';
    this.stderr = '';
    this.exit = null;
    this.child = spawn(file, args, { stdio: ['ignore', 'pipe', 'pipe'], ...options });
    this.exited = new Promise((resolve) => {
      // 'close' comes after 'exit' once the output pipes are drained too, so
      // the last lines a process printed are in stdout/stderr when this resolves.
      this.child.once('close', (code, signal) => {
        this.exit = { code, signal };
        resolve(this.exit);
      });
      this.child.once('error', (err) => {
        this.exit = { error: err };
        resolve(this.exit);
      });
    });
    const keep = (text, chunk) => (text + chunk).slice(-OUTPUT_LIMIT);
    this.child.stdout.setEncoding('utf8').on('data', (chunk) => { this.stdout = keep(this.stdout, chunk); });
    this.child.stderr.setEncoding('utf8').on('data', (chunk) => { this.stderr = keep(this.stderr, chunk); });
  }

  // Resolves with the first stdout match of `pattern`; rejects if the process
  // exits first or nothing matches within timeoutMs.
  waitForLine(pattern, timeoutMs) {
    return new Promise((resolve, reject) => {
      const check = () => {
        const match = this.stdout.match(pattern);
        if (match) finish(() => resolve(match));
      };
      const onExit = () => finish(() => reject(new Error(`${this.name} exited (${JSON.stringify(this.exit)}) before printing ${pattern}`)));
      const timer = setTimeout(
        () => finish(() => reject(new Error(`${this.name} printed no line matching ${pattern} within ${timeoutMs} ms`))),
        timeoutMs,
      );
      const finish = (settle) => {
        clearTimeout(timer);
        this.child.stdout.off('data', check);
        this.child.off('close', onExit);
        settle();
      };
      this.child.stdout.on('data', check);
      this.child.once('close', onExit);
      check();
      if (this.exit) onExit();
    });
  }

  // SIGTERM, then SIGKILL if the process has not gone within graceMs. The
  // grace timer is cleared once the process has gone: left running, it would
  // keep the test file's process alive for the rest of graceMs.
  async stop(graceMs = 3000) {
    if (this.exit) return this.exit;
    this.child.kill('SIGTERM');
    let timer;
    const timeout = new Promise((resolve) => { timer = setTimeout(resolve, graceMs, 'timeout'); });
    try {
      if ((await Promise.race([this.exited, timeout])) === 'timeout') {
        this.child.kill('SIGKILL');
        await this.exited;
      }
    } finally {
      clearTimeout(timer);
    }
    return this.exit;
  }

  report() {
    return `--- ${this.name} exit: ${JSON.stringify(this.exit)}\n--- ${this.name} stdout:\n${this.stdout}\n--- ${this.name} stderr:\n${this.stderr}`;
  }
}
