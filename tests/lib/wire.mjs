// An independent JavaScript reading of the datagram layout documented in
// shared/protocol/wire.hpp, with the link's HMAC signing, for tests that play
// the other end of the link.

import crypto from 'node:crypto';

export const HEADER_SIZE = 28;
export const MAGIC = 0x4c54;
export const PROTOCOL_VERSION = 3;
export const TAG_SIZE = 16;
export const TYPE_DRIVE_COMMAND = 1;
export const TYPE_ODOMETRY = 2;
export const TYPE_TIME_REQUEST = 3;
export const TYPE_TIME_REPLY = 4;
export const TYPE_HELLO = 11;
export const TYPE_WELCOME = 12;
export const ODOMETRY_SIZE = 72;

export function decodeHeader(buf) {
  if (buf.length < HEADER_SIZE) throw new Error(`datagram of ${buf.length} bytes is shorter than the header`);
  return {
    magic: buf.readUInt16BE(0),
    version: buf.readUInt8(2),
    type: buf.readUInt8(3),
    tagSize: buf.readUInt8(4),
    reserved: buf.readUInt8(5),
    payloadSize: buf.readUInt16BE(6),
    sessionId: buf.readUInt32BE(8),
    sequence: buf.readBigUInt64BE(12),
    sendTimeNs: buf.readBigInt64BE(20),
  };
}

export const DRIVE_COMMAND_SIZE = 136;

export function decodeDriveCommand(buf) {
  const header = decodeHeader(buf);
  const earlier = [];
  const count = buf.readUInt8(HEADER_SIZE + 32);
  for (let i = 0; i < count; ++i) {
    const at = HEADER_SIZE + 40 + 32 * i;
    earlier.push({ sequence: buf.readBigUInt64BE(at), execTimeNs: buf.readBigInt64BE(at + 8), speedMps: buf.readDoubleBE(at + 16), curvaturePerM: buf.readDoubleBE(at + 24) });
  }
  return {
    header,
    execTimeNs: buf.readBigInt64BE(HEADER_SIZE),
    speedMps: buf.readDoubleBE(HEADER_SIZE + 8),
    curvaturePerM: buf.readDoubleBE(HEADER_SIZE + 16),
    sequence: buf.readBigUInt64BE(HEADER_SIZE + 24),
    earlier,
  };
}

// The truncated HMAC-SHA-256 tag over everything before it.
export function tagOf(key, signedPart) {
  return crypto.createHmac('sha256', key).update(signedPart).digest().subarray(0, TAG_SIZE);
}

export function verify(key, buf) {
  const { tagSize, payloadSize } = decodeHeader(buf);
  if (tagSize !== TAG_SIZE || buf.length !== HEADER_SIZE + payloadSize + TAG_SIZE) return false;
  const end = HEADER_SIZE + payloadSize;
  return crypto.timingSafeEqual(tagOf(key, buf.subarray(0, end)), buf.subarray(end));
}

// A datagram with room for the tag, signed with `key` (or left unsigned when key is null).
export function datagram({ type, sessionId, sequence, sendTimeNs, payload = Buffer.alloc(0), key }) {
  const signed = key ? TAG_SIZE : 0;
  const buf = Buffer.alloc(HEADER_SIZE + payload.length + signed);
  buf.writeUInt16BE(MAGIC, 0);
  buf.writeUInt8(PROTOCOL_VERSION, 2);
  buf.writeUInt8(type, 3);
  buf.writeUInt8(signed, 4);
  buf.writeUInt8(0, 5);
  buf.writeUInt16BE(payload.length, 6);
  buf.writeUInt32BE(sessionId, 8);
  buf.writeBigUInt64BE(BigInt(sequence), 12);
  buf.writeBigInt64BE(BigInt(sendTimeNs), 20);
  payload.copy(buf, HEADER_SIZE);
  if (key) tagOf(key, buf.subarray(0, HEADER_SIZE + payload.length)).copy(buf, HEADER_SIZE + payload.length);
  return buf;
}

export function odometryPayload({ measuredAtNs, x = 0, y = 0, heading = 0, speed = 0, turnRate = 0, lastCommand = 0n, late = 0, stale = 0, flags = 0, received = 0 }) {
  const p = Buffer.alloc(ODOMETRY_SIZE);
  p.writeBigInt64BE(BigInt(measuredAtNs), 0);
  p.writeDoubleBE(x, 8);
  p.writeDoubleBE(y, 16);
  p.writeDoubleBE(heading, 24);
  p.writeDoubleBE(speed, 32);
  p.writeDoubleBE(turnRate, 40);
  p.writeBigUInt64BE(BigInt(lastCommand), 48);
  p.writeUInt32BE(late, 56);
  p.writeUInt32BE(stale, 60);
  p.writeUInt32BE(flags, 64);
  p.writeUInt32BE(received, 68);
  return p;
}

// A command with no earlier ones repeated.
export function driveCommandPayload({ execTimeNs, speed = 0, curvature = 0, sequence = 1n }) {
  const p = Buffer.alloc(DRIVE_COMMAND_SIZE);
  p.writeBigInt64BE(BigInt(execTimeNs), 0);
  p.writeDoubleBE(speed, 8);
  p.writeDoubleBE(curvature, 16);
  p.writeBigUInt64BE(BigInt(sequence), 24);
  return p;
}

export function timeReplyPayload(requestSentNs, requestReceivedNs) {
  const p = Buffer.alloc(16);
  p.writeBigInt64BE(BigInt(requestSentNs), 0);
  p.writeBigInt64BE(BigInt(requestReceivedNs), 8);
  return p;
}

// Wall-clock time in nanoseconds, to the microsecond.
export function nowNs() {
  return BigInt(Math.round((performance.timeOrigin + performance.now()) * 1000)) * 1000n;
}
