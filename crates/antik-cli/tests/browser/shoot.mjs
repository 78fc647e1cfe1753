// A screenshot of an antik view page in headless Chromium:
//   node tests/browser/shoot.mjs PAGE.html OUT.png [--frame K] [--spheres] [--size WxH]
// (the README's pictures are made so).
import { chromium } from 'playwright-core';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const args = process.argv.slice(2);
const opt = (name) => { const i = args.indexOf(name); return i >= 0 ? args[i + 1] : undefined; };
const [page, out] = args;
const [w, h] = (opt('--size') || '1000x640').split('x').map(Number);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
    '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run'],
});
const p = await browser.newPage({ viewport: { width: w, height: h } });
await p.goto(pathToFileURL(path.resolve(page)).href);
await p.waitForFunction(() => window.antikView && window.antikView.ready, null, { timeout: 60000 });
if (opt('--frame')) await p.evaluate((k) => window.antikView.setFrame(k), +opt('--frame'));
if (args.includes('--spheres')) await p.evaluate(() => window.antikView.showSpheres(true));
await p.screenshot({ path: out });
await browser.close();
