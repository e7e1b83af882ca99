import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import react from '@vitejs/plugin-react';
import type { Plugin } from 'vite';
import { defineConfig } from 'vitest/config';

/**
 * A gzip twin (`name.js.gz`) of every script and style sheet the build writes: the server sends
 * it to browsers that accept gzip (backend/babbler/server/assets.py), compressed once, here.
 */
function precompress(): Plugin {
  return {
    name: 'babbler-precompress',
    apply: 'build',
    writeBundle(options, bundle) {
      for (const name of Object.keys(bundle)) {
        if (!/\.(js|css)$/.test(name) || options.dir === undefined) continue;
        const file = join(options.dir, name);
        writeFileSync(`${file}.gz`, gzipSync(readFileSync(file), { level: 9 }));
      }
    },
  };
}

// The backend (`babbler serve`, 127.0.0.1:8000) serves the built page: dist/index.html at `/`,
// dist/assets at `/assets` and the other top-level files of dist (copied from public/) by name.
// In development `vite` serves the page on 127.0.0.1:5173 and forwards the API to the backend.
const backend = 'http://127.0.0.1:8000';

export default defineConfig({
  plugins: [react(), precompress()],
  // plotly.js's sources (plotly.js/lib/core, src/plots/plotly.ts) refer to Node's `global`.
  define: { global: 'globalThis' },
  build: {
    outDir: 'dist',
    assetsDir: 'assets',
    // Never inline assets as data: URLs (the capture worklet included): a strict CSP forbids them.
    assetsInlineLimit: 0,
    target: 'es2022',
    // plotly.js (its core: scatter traces only) is one ~1 MB chunk of its own, loaded lazily (src/plots/plotly.ts).
    chunkSizeWarningLimit: 1200,
  },
  // The capture worklet is bundled like a module worker: one self-contained ES module file.
  worker: { format: 'es' },
  server: {
    host: '127.0.0.1',
    port: 5173,
    strictPort: true,
    proxy: {
      '/api': { target: backend },
      '/ws': { target: backend, ws: true },
    },
  },
  test: {
    include: ['src/**/*.test.ts'],
    environment: 'node',
    // The resampler's long-run tests take about 1 s on an idle core; leave room for a busy machine.
    testTimeout: 30_000,
  },
});
