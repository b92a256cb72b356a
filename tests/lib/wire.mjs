// An independent JavaScript reading of the datagram layout documented in
// shared/protocol/wire.hpp, for tests that play the other end of the link.

export const HEADER_SIZE = 28;
export const MAGIC = 0x4c54;
export const TYPE_DRIVE_COMMAND = 1;
export const TYPE_ODOMETRY = 2;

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

export function decodeDriveCommand(buf) {
  const header = decodeHeader(buf);
  return {
    header,
    execTimeNs: buf.readBigInt64BE(HEADER_SIZE),
    speedMps: buf.readDoubleBE(HEADER_SIZE + 8),
    curvaturePerM: buf.readDoubleBE(HEADER_SIZE + 16),
  };
}

export const ODOMETRY_SIZE = 72;

export function encodeOdometry({ sessionId, sequence, sendTimeNs, measuredAtNs, x = 0, y = 0, heading = 0, speed = 0, turnRate = 0, lastCommand = 0n, late = 0, stale = 0, flags = 0, received = 0 }) {
  const buf = Buffer.alloc(HEADER_SIZE + ODOMETRY_SIZE);
  buf.writeUInt16BE(MAGIC, 0);
  buf.writeUInt8(1, 2);
  buf.writeUInt8(TYPE_ODOMETRY, 3);
  buf.writeUInt8(0, 4);
  buf.writeUInt8(0, 5);
  buf.writeUInt16BE(ODOMETRY_SIZE, 6);
  buf.writeUInt32BE(sessionId, 8);
  buf.writeBigUInt64BE(BigInt(sequence), 12);
  buf.writeBigInt64BE(BigInt(sendTimeNs), 20);
  buf.writeBigInt64BE(BigInt(measuredAtNs), HEADER_SIZE);
  buf.writeDoubleBE(x, HEADER_SIZE + 8);
  buf.writeDoubleBE(y, HEADER_SIZE + 16);
  buf.writeDoubleBE(heading, HEADER_SIZE + 24);
  buf.writeDoubleBE(speed, HEADER_SIZE + 32);
  buf.writeDoubleBE(turnRate, HEADER_SIZE + 40);
  buf.writeBigUInt64BE(BigInt(lastCommand), HEADER_SIZE + 48);
  buf.writeUInt32BE(late, HEADER_SIZE + 56);
  buf.writeUInt32BE(stale, HEADER_SIZE + 60);
  buf.writeUInt32BE(flags, HEADER_SIZE + 64);
  buf.writeUInt32BE(received, HEADER_SIZE + 68);
  return buf;
}

export function nowNs() {
  return BigInt(Date.now()) * 1000000n;
}
