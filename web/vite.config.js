import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vite';

// `npm run dev` serves the console with hot reload and forwards the API and the
// state WebSocket to a running leadtime-server (LEADTIME_SERVER, default :8080).
const server = process.env.LEADTIME_SERVER ?? 'http://127.0.0.1:8080';

// The console tells the server its version (client_info, docs/console-frames.md).
const { version } = JSON.parse(readFileSync(new URL('./package.json', import.meta.url), 'utf8'));

export default defineConfig({
  base: '/',
  define: { __CONSOLE_VERSION__: JSON.stringify(version) },
  build: {
    outDir: 'dist',
    emptyOutDir: true,
    assetsDir: 'assets',
    // three.js alone is ~700 kB minified; one chunk is fine for a LAN-served console.
    chunkSizeWarningLimit: 1000,
    // Three pages: the console, the experimenter pages, and the benchmark of
    // the console's per-frame JavaScript (bench.html, run by
    // tests/browser/bench_console.mjs).
    rolldownOptions: {
      input: {
        main: fileURLToPath(new URL('./index.html', import.meta.url)),
        experimenter: fileURLToPath(new URL('./experimenter.html', import.meta.url)),
        bench: fileURLToPath(new URL('./bench.html', import.meta.url)),
      },
    },
  },
  server: {
    // The console imports docs/console-frames.schema.json from beside web/.
    fs: { allow: [fileURLToPath(new URL('..', import.meta.url))] },
    proxy: {
      '/api': { target: server, changeOrigin: true },
      '/ws': { target: server, ws: true, changeOrigin: true },
    },
  },
});
