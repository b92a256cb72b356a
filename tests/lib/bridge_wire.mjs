// The haptic bridge's binary frames (shared/protocol/bridge_wire.hpp), for
// tests that play a bridge against the real server.

const MAGIC = 0x4c42;
const VERSION = 1;
export const DEVICE_FRAME_SIZE = 4 + 8 + 8 + 24 + 24 + 4 + 4;
export const HANDLE_FRAME_SIZE = 4 + 8 + 8 + 24 + 24 + 8 + 8 + 24 + 4;
export const DEVICE_ENGAGED = 1;
export const HANDLE_ACTIVE = 1;

export function deviceFrame({ seq, timeNs = 0n, position = [0, 0, 0], velocity = [0, 0, 0], buttons = 0, flags = DEVICE_ENGAGED }) {
  const b = Buffer.alloc(DEVICE_FRAME_SIZE);
  let o = 0;
  b.writeUInt16BE(MAGIC, o); o += 2;
  b.writeUInt8(VERSION, o++);
  b.writeUInt8(1, o++);
  b.writeBigUInt64BE(BigInt(seq), o); o += 8;
  b.writeBigInt64BE(BigInt(timeNs), o); o += 8;
  for (const v of [...position, ...velocity]) { b.writeDoubleBE(v, o); o += 8; }
  b.writeUInt32BE(buttons, o); o += 4;
  b.writeUInt32BE(flags, o);
  return b;
}

export function parseHandleFrame(buf) {
  if (buf.length !== HANDLE_FRAME_SIZE) throw new Error(`handle frame of ${buf.length} bytes`);
  if (buf.readUInt16BE(0) !== MAGIC || buf.readUInt8(2) !== VERSION || buf.readUInt8(3) !== 2) throw new Error('not a handle frame');
  let o = 4;
  const seq = buf.readBigUInt64BE(o); o += 8;
  const serverTimeNs = buf.readBigInt64BE(o); o += 8;
  const vec = () => { const v = [buf.readDoubleBE(o), buf.readDoubleBE(o + 8), buf.readDoubleBE(o + 16)]; o += 24; return v; };
  const position = vec();
  const velocity = vec();
  const stiffness = buf.readDoubleBE(o); o += 8;
  const damping = buf.readDoubleBE(o); o += 8;
  const environmentForce = vec();
  const flags = buf.readUInt32BE(o);
  return { seq, serverTimeNs, position, velocity, stiffness, damping, environmentForce, flags };
}
