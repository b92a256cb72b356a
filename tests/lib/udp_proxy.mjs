// A UDP proxy between a leadtime-server and a leadtime-agent, as an attacker
// on the path would run one: it forwards both ways and keeps a copy of every
// datagram the server sent, with when it passed.

import dgram from 'node:dgram';

function bound(socket, port = 0) {
  return new Promise((resolve, reject) => {
    socket.once('error', reject);
    socket.bind(port, '127.0.0.1', () => resolve(socket));
  });
}

export async function startUdpProxy(agentPort) {
  const front = await bound(dgram.createSocket('udp4'));  // the server sends here
  const back = await bound(dgram.createSocket('udp4'));   // and the agent sees this one
  const captured = [];
  let server = null;
  const proxy = {
    port: front.address().port,
    captured,
    agentPort,
    close() {
      front.close();
      back.close();
    },
  };
  front.on('message', (msg, rinfo) => {
    server = rinfo;
    captured.push({ at: performance.now(), bytes: Buffer.from(msg) });
    back.send(msg, proxy.agentPort, '127.0.0.1');
  });
  back.on('message', (msg) => {
    if (server) front.send(msg, server.port, server.address);
  });
  return proxy;
}
