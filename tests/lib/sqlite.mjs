// Reads a test's database with Debian's sqlite3 command-line shell.

import { execFileSync } from 'node:child_process';

export function query(dbPath, sql) {
  const out = execFileSync('sqlite3', ['-readonly', '-json', dbPath, sql], { encoding: 'utf8' });
  return out.trim() === '' ? [] : JSON.parse(out);
}
