// Loads antik view pages in headless Chromium (Debian's /usr/bin/chromium, or
// $CHROMIUM) and checks them: no console error, no network request, the robot
// drawn in its colour, the slider and the sphere toggle changing the picture
// where they should, collisions drawn red, and each page's screenshot against
// its golden image within a tolerance. `node view.mjs CASES.json`; tests/view.rs
// writes the cases. UPDATE_GOLDEN=1 writes the goldens instead of comparing.
import { chromium } from 'playwright-core';
import { PNG } from 'pngjs';
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const cases = JSON.parse(fs.readFileSync(process.argv[2], 'utf8'));
const update = process.env.UPDATE_GOLDEN === '1';
const failures = [];
const fail = (c, m) => { failures.push(`${c.name}: ${m}`); console.log(`FAIL ${c.name}: ${m}`); };

function hsv(r, g, b) {
  const mx = Math.max(r, g, b), mn = Math.min(r, g, b), d = mx - mn;
  let h = 0;
  if (d > 0) {
    if (mx === r) h = ((g - b) / d) % 6;
    else if (mx === g) h = (b - r) / d + 2;
    else h = (r - g) / d + 4;
  }
  return [(h * 60 + 360) % 360, mx ? d / mx : 0, mx / 255];
}
const hueGap = (a, b) => Math.min(Math.abs(a - b), 360 - Math.abs(a - b));
// Pixels of a colour: hue within `tol` degrees, saturated and not dark.
function ofColour(png, rgb, tol) {
  const [h0] = hsv(rgb[0] * 255, rgb[1] * 255, rgb[2] * 255);
  const mask = new Uint8Array(png.width * png.height);
  let n = 0;
  for (let i = 0; i < mask.length; i++) {
    const d = png.data;
    const [h, s, v] = hsv(d[4 * i], d[4 * i + 1], d[4 * i + 2]);
    if (s > 0.45 && v > 0.25 && hueGap(h, h0) <= tol) { mask[i] = 1; n++; }
  }
  return { mask, n };
}
// Pixels that differ by more than `by` in some channel.
function differing(a, b, by, where) {
  let n = 0;
  for (let i = 0; i < a.width * a.height; i++) {
    if (where && !where(i)) continue;
    for (let k = 0; k < 3; k++) {
      if (Math.abs(a.data[4 * i + k] - b.data[4 * i + k]) > by) { n++; break; }
    }
  }
  return n;
}

// The pixels that differ by more than `by` in some channel, as a mask.
function changed(a, b, by) {
  const mask = new Uint8Array(a.width * a.height);
  let n = 0;
  for (let i = 0; i < mask.length; i++) {
    for (let k = 0; k < 3; k++) {
      if (Math.abs(a.data[4 * i + k] - b.data[4 * i + k]) > by) { mask[i] = 1; n++; break; }
    }
  }
  return { mask, n };
}

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--no-first-run', '--disable-quic', '--font-render-hinting=none'],
});
for (const c of cases) {
  const page = await browser.newPage({ viewport: { width: 800, height: 600 }, deviceScaleFactor: 1 });
  const errors = [], requests = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('request', (r) => { if (!r.url().startsWith('file:')) requests.push(r.url()); });
  const shot = async () => PNG.sync.read(await page.screenshot());
  try {
    await page.goto(pathToFileURL(path.resolve(c.page)).href);
    await page.waitForFunction(() => window.antikView && window.antikView.ready, null, { timeout: 60000 });
    const first = await shot();
    // The robot: where the picture changes when it is hidden; and, where its
    // colour is a saturated one, pixels of that hue there.
    await page.evaluate(() => window.antikView.showRobot(false));
    const bare = await shot();
    await page.evaluate(() => window.antikView.showRobot(true));
    const robot = changed(first, bare, 24);
    const colour = await page.evaluate(() => window.antikView.robotColor);
    const [, sat] = hsv(colour[0] * 255, colour[1] * 255, colour[2] * 255);
    const hued = sat > 0.45 ? ofColour(first, colour, 10) : null;
    const inHue = hued ? hued.mask.reduce((n, v, i) => n + (v && robot.mask[i]), 0) : robot.n;
    console.log(`${c.name}: robot on ${robot.n} pixels, ${inHue} of them in its colour`);
    if (robot.n < (c.robotPixels || 300) || inHue < 0.5 * robot.n) {
      fail(c, `robot on ${robot.n} pixels, ${inHue} in its colour ${colour}`);
    }
    if (c.golden) {
      if (update || !fs.existsSync(c.golden)) {
        if (!update) fail(c, `no golden ${c.golden} (UPDATE_GOLDEN=1 writes it)`);
        else fs.writeFileSync(c.golden, PNG.sync.write(first));
      } else {
        const g = PNG.sync.read(fs.readFileSync(c.golden));
        if (g.width !== first.width || g.height !== first.height) fail(c, 'golden of another size');
        else {
          const n = differing(first, g, 48);
          const share = n / (g.width * g.height);
          console.log(`${c.name}: ${(100 * share).toFixed(2)} % of pixels off the golden`);
          if (share > (c.goldenTolerance || 0.02)) {
            fail(c, `${(100 * share).toFixed(2)} % of pixels differ from ${c.golden}`);
            fs.writeFileSync(c.golden.replace(/\.png$/, '.actual.png'), PNG.sync.write(first));
          }
        }
      }
    }
    if (c.slideTo !== undefined) {
      await page.locator('#frame').fill(String(c.slideTo));
      const label = await page.locator('#frame-label').textContent();
      if (!label.startsWith(`${c.slideTo + 1}/`)) fail(c, `the slider says ${label}`);
      const moved = await shot();
      // Where the arm was, the picture changed.
      const n = differing(first, moved, 40, (i) => robot.mask[i]);
      console.log(`${c.name}: ${n} arm pixels changed by the slider`);
      if (n < 200) fail(c, `moving the slider changed only ${n} pixels where the arm is`);
      if (c.collideAt !== undefined) {
        await page.locator('#frame').fill(String(c.collideAt));
        const hit = ofColour(await shot(), [0.84, 0.1, 0.1], 8).n;
        const text = await page.locator('#info').textContent();
        await page.locator('#frame').fill(String(c.freeAt));
        const free = ofColour(await shot(), [0.84, 0.1, 0.1], 8).n;
        console.log(`${c.name}: ${hit} red pixels in collision, ${free} when free`);
        if (hit < 100 || free > 20) fail(c, `collision red: ${hit} pixels in collision, ${free} free`);
        if (!text.includes('in collision')) fail(c, `the info says ${text}`);
      }
    }
    if (c.slideTo !== undefined) {
      // Play moves the slider on; a second click stops it.
      const before = await page.locator('#frame-label').textContent();
      await page.locator('#play').click();
      const moved = await page.waitForFunction((b) => document.getElementById('frame-label').textContent !== b,
        before, { timeout: 10000 }).then(() => true, () => false);
      // (While playing, software rendering may keep the page too busy for a
      // pointer click to be judged stable: the stop is a DOM click.)
      await page.evaluate(() => document.getElementById('play').click());
      if (!moved) fail(c, `play left the slider at ${before}`);
    }
    if (c.orbit) {
      // Dragging over the canvas turns the camera.
      const before = await shot();
      await page.mouse.move(600, 300);
      await page.mouse.down();
      await page.mouse.move(450, 340, { steps: 8 });
      await page.mouse.up();
      const n = differing(before, await shot(), 40);
      console.log(`${c.name}: ${n} pixels changed by an orbit drag`);
      if (n < 2000) fail(c, `an orbit drag changed only ${n} pixels`);
    }
    if (c.legend) {
      const t = await page.locator('#legend').textContent();
      if (!t.includes(c.legend)) fail(c, `the legend lacks "${c.legend}": ${t}`);
    }
    if (c.spheres) {
      await page.locator('#frame').fill('0').catch(() => {});
      const before = await shot();
      await page.locator('#show-spheres').check();
      const n = differing(before, await shot(), 30);
      console.log(`${c.name}: ${n} pixels changed by the sphere toggle`);
      if (n < 500) fail(c, `the sphere toggle changed only ${n} pixels`);
    }
    if (c.warnings) {
      const w = await page.locator('#warnings').textContent();
      for (const s of c.warnings) if (!w.includes(s)) fail(c, `the page's warnings lack "${s}": ${w}`);
    }
  } catch (e) {
    fail(c, String(e));
  }
  if (errors.length) fail(c, `console errors: ${errors.join(' | ')}`);
  if (requests.length) fail(c, `network requests: ${requests.join(' ')}`);
  await page.close();
}
await browser.close();
console.log(failures.length ? `${failures.length} failures` : `all ${cases.length} pages passed`);
process.exit(failures.length ? 1 : 0);
