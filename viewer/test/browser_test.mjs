// The web viewer in a real browser: Debian's Chromium, headless, driven by Playwright (playwright-core,
// no browser download), WebGL on Chromium's software renderer.
//   node browser_test.mjs RESULTS_DIR [SCREENSHOT.png [RESULTS_360_DIR]]
// RESULTS_DIR is what regard run wrote (viewer.html at its root). Checks: the page loads without
// console errors; the canvas is not blank (pixel statistics); switching the heat map off changes the
// picture; clicking the most looked-at product shows its name and dwell time; the difference view and
// a participant's page load too; the title names the study; and the root page works served by a
// static web server as well, with a loading indicator (what, how many MB) while a slow connection
// brings the data. Exit 0 when every check holds, 1 with the failures listed.
import { chromium } from 'playwright-core';
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { createServer } from 'node:http';
import { tmpdir } from 'node:os';
import { extname, join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const [results, screenshot, inside360] = process.argv.slice(2);
if (!results) {
  console.error('usage: node browser_test.mjs RESULTS_DIR [SCREENSHOT.png [RESULTS_360_DIR]]');
  process.exit(2);
}
const executablePath = process.env.REGARD_CHROMIUM || '/usr/bin/chromium';
if (!existsSync(executablePath)) {
  console.error('no Chromium at ' + executablePath + ' (apt install chromium, or set REGARD_CHROMIUM)');
  process.exit(77); // ctest: skipped
}

const failures = [];
function check(ok, what) {
  console.log((ok ? 'ok     ' : 'FAILED ') + what);
  if (!ok) failures.push(what);
}

// Pixel statistics of the canvas as drawn: the share of pixels that are not the background, the
// number of distinct colours (to 4 bits a channel), and the pixels themselves (RGBA, for differences).
async function canvasStats(page) {
  return page.evaluate(() => {
    const c = document.getElementById('scene');
    const w = c.width, h = c.height;
    const copy = document.createElement('canvas');
    copy.width = w;
    copy.height = h;
    const g = copy.getContext('2d');
    g.drawImage(c, 0, 0);
    const px = g.getImageData(0, 0, w, h).data;
    let notBackground = 0;
    const colours = new Set();
    for (let i = 0; i < px.length; i += 4) {
      if (Math.abs(px[i] - 0xf4) + Math.abs(px[i + 1] - 0xf4) + Math.abs(px[i + 2] - 0xf4) > 12) notBackground++;
      colours.add((px[i] >> 4) * 256 + (px[i + 1] >> 4) * 16 + (px[i + 2] >> 4));
    }
    return { w, h, covered: notBackground / (w * h), colours: colours.size, pixels: Array.from(px) };
  });
}
function meanDifference(a, b) {
  let sum = 0;
  for (let i = 0; i < a.pixels.length; i += 4)
    sum += Math.abs(a.pixels[i] - b.pixels[i]) + Math.abs(a.pixels[i + 1] - b.pixels[i + 1]) + Math.abs(a.pixels[i + 2] - b.pixels[i + 2]);
  return sum / (3 * (a.pixels.length / 4));
}
// A page's first screen against its checked-in picture (REGARD_REFERENCES/<name>.png), in the
// browser itself (both decoded on a canvas): the mean difference per channel and the share of pixels
// off by more than 48 levels must stay small, or layout, colours or text moved. With
// REGARD_UPDATE_REFERENCES=1 the screenshot becomes the reference.
async function compareWithReference(page, name) {
  const dir = process.env.REGARD_REFERENCES;
  if (!dir) return check(false, name + ': REGARD_REFERENCES is not set');
  const shot = await page.screenshot();
  const reference = join(dir, name + '.png');
  if (process.env.REGARD_UPDATE_REFERENCES === '1') {
    writeFileSync(reference, shot);
    console.log('wrote ' + reference);
    return;
  }
  if (!existsSync(reference)) return check(false, name + ': no reference picture ' + reference);
  const d = await page.evaluate(async ([a, b]) => {
    const load = (src) => new Promise((ok, bad) => {
      const im = new Image();
      im.onload = () => ok(im);
      im.onerror = () => bad(new Error('not a picture'));
      im.src = 'data:image/png;base64,' + src;
    });
    const [x, y] = await Promise.all([load(a), load(b)]);
    if (x.width !== y.width || x.height !== y.height) return { size: [x.width, x.height, y.width, y.height] };
    const pixels = (im) => {
      const c = document.createElement('canvas');
      c.width = im.width, c.height = im.height;
      const g = c.getContext('2d');
      g.drawImage(im, 0, 0);
      return g.getImageData(0, 0, im.width, im.height).data;
    };
    const p = pixels(x), q = pixels(y);
    let sum = 0, off = 0;
    for (let i = 0; i < p.length; i += 4) {
      let worst = 0;
      for (let c = 0; c < 3; c++) {
        const e = Math.abs(p[i + c] - q[i + c]);
        sum += e, worst = Math.max(worst, e);
      }
      off += worst > 48;
    }
    return { mean: sum / (3 * p.length / 4), share: off / (p.length / 4) };
  }, [shot.toString('base64'), readFileSync(reference).toString('base64')]);
  if (d.size) return check(false, name + ': the screenshot is ' + d.size[0] + ' x ' + d.size[1] + ', the reference ' + d.size[2] + ' x ' + d.size[3]);
  check(d.mean < 3 && d.share < 0.02, name + ' looks as its reference (mean difference ' + d.mean.toFixed(2) + ' levels, ' + (100 * d.share).toFixed(2) + ' % of pixels off)');
}

async function waitReady(page, what) {
  await page.waitForFunction(() => window.regardViewer && window.regardViewer.state !== 'loading', null, { timeout: 60000 });
  const state = await page.evaluate(() => ({ state: window.regardViewer.state, errors: window.regardViewer.errors }));
  check(state.state === 'ready', what + ' is ready' + (state.errors.length ? ' (' + state.errors.join('; ') + ')' : ''));
}

const profile = mkdtempSync(join(tmpdir(), 'regard-chromium-'));
const browser = await chromium.launchPersistentContext(profile, {
  executablePath,
  headless: true,
  viewport: { width: 1100, height: 700 },
  args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
         '--disable-sync', '--enable-unsafe-swiftshader', '--use-angle=swiftshader'],
});
try {
  const page = browser.pages()[0] || (await browser.newPage());
  const consoleErrors = [];
  page.on('console', (m) => m.type() === 'error' && consoleErrors.push(m.text()));
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  await page.goto(pathToFileURL(resolve(results, 'viewer.html')).href);
  await waitReady(page, 'viewer.html');
  const config = await page.evaluate(() => window.REGARD_VIEWER);
  check(await page.isHidden('#loading'), 'once the scene is in, the loading indicator is gone');
  check((await page.evaluate(() => window.regardViewer.inside)) === false, 'a shelf is seen from outside');
  const title = await page.title();
  check(title.startsWith('study: '), 'the title names the study: "' + title + '"');
  const first = config.views.find((v) => v.key === config.initial);
  check(first && first.kind === 'subgroup', 'the page opens on a subgroup (' + config.initial + ')');
  // Not blank: the shelf and its products fill much of the canvas in many colours.
  const heat = await canvasStats(page);
  check(heat.covered > 0.2, 'the canvas is not blank: ' + (100 * heat.covered).toFixed(1) + ' % of pixels are not background');
  check(heat.colours > 40, 'the picture has ' + heat.colours + ' distinct colours (the grey scene and the heat map)');
  // The heat map off: the original materials, another picture.
  await page.click('#heat');
  const plain = await canvasStats(page);
  const off = meanDifference(heat, plain);
  check(off > 1.0, 'switching the heat map off changes the picture (mean difference ' + off.toFixed(2) + ' levels)');
  await page.click('#heat');
  const back = await canvasStats(page);
  check(meanDifference(heat, back) < 0.5, 'switching it on again gives the first picture back');
  // Clicking the most looked-at product shows its figures.
  const stats = first.stats;
  const byDwell = Object.entries(stats).sort((a, b) => b[1][0][1] - a[1][0][1]);
  let clicked = false;
  for (const [name, rows] of byDwell.slice(0, 5)) {
    const at = await page.evaluate((n) => window.regardViewer.screenOf(n), name);
    if (!at || at.x < 0 || at.y < 0 || at.x > 1100 - 300 || at.y > 700) continue;
    await page.mouse.click(at.x, at.y);
    const shown = await page.textContent('#info');
    if (!shown.includes(name)) continue;
    const dwell = Number(rows[0][1]).toFixed(rows[0][2]);
    check(shown.includes('dwell time') && shown.includes(dwell + ' s'), 'clicking ' + name + ' shows its dwell time (' + dwell + ' s): "' + shown.slice(0, 120) + '"');
    clicked = true;
    break;
  }
  check(clicked, 'one of the five most looked-at products can be clicked');
  if (screenshot) await page.screenshot({ path: screenshot });
  await compareWithReference(page, 'viewer');
  // The difference view, through the view switch.
  const diff = config.views.find((v) => v.kind === 'difference');
  if (diff) {
    await page.selectOption('#view', diff.key);
    await waitReady(page, 'the difference view ' + diff.key);
    const d = await canvasStats(page);
    check(meanDifference(heat, d) > 1.0, 'the difference view shows another picture');
    const legend = await page.textContent('#legend');
    check(legend.includes('−') && legend.includes('+'), 'its colour scale runs from − to +: "' + legend.trim() + '"');
  }
  // A participant's own page.
  const participant = config.views.find((v) => v.kind === 'participant');
  if (participant) {
    await page.goto(pathToFileURL(resolve(results, participant.page)).href);
    await waitReady(page, participant.page);
    check((await page.evaluate(() => window.regardViewer.view)) === participant.key, 'it opens on ' + participant.key);
  }
  // The reports' first screens: the index, a participant's page and a comparison's (navigation,
  // titles, renders with their colour bars, close-ups, tables) against their reference pictures.
  for (const [name, file] of [['index', 'index.html'], ['participant', 'participants/expert-01/report.html'],
                              ['comparison', 'comparisons/experts-vs-novices/report.html']]) {
    await page.goto(pathToFileURL(resolve(results, file)).href);
    if (name !== 'index') {
      const nav = await page.textContent('nav');
      check(nav.includes('study ') && nav.includes('data:'), name + ' page opens with its links: "' + nav.trim() + '"');
    }
    await compareWithReference(page, name);
  }
  // A study on a 360° video sphere: seen from its centre, looking around with a drag.
  if (inside360) {
    await page.goto(pathToFileURL(resolve(inside360, 'viewer.html')).href);
    await waitReady(page, 'the 360° study\'s viewer');
    check((await page.evaluate(() => window.regardViewer.inside)) === true, 'a video sphere is seen from within');
    const before = await canvasStats(page);
    check(before.covered > 0.9, 'from within, the sphere fills the canvas: ' + (100 * before.covered).toFixed(1) + ' %');
    await page.mouse.move(400, 350);
    await page.mouse.down();
    await page.mouse.move(250, 350, { steps: 5 });
    await page.mouse.up();
    const after = await canvasStats(page);
    check(meanDifference(before, after) > 1.0, 'a drag looks around (mean difference ' + meanDifference(before, after).toFixed(2) + ' levels)');
    check((await page.textContent('#controls-hint')).includes('look around'), 'and the hint says so');
  }
  // The same pages from a static web server (any server that serves files will do).
  const server = createServer((req, res) => {
    const name = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    if (name === '/favicon.ico') return res.writeHead(204).end(); // the browser asks; the results have none
    const path = resolve(results, '.' + name);
    if (!path.startsWith(resolve(results)) || !existsSync(path)) return res.writeHead(404).end();
    const type = { '.html': 'text/html', '.js': 'text/javascript', '.png': 'image/png' }[extname(path)] || 'application/octet-stream';
    res.writeHead(200, { 'content-type': type }).end(readFileSync(path));
  });
  await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
  try {
    // A slow connection: the first view's data arrives after a second, and meanwhile the indicator
    // says what is loading and how big it is.
    await page.route('**/viewer/data/*.js', async (route) => {
      await new Promise((ok) => setTimeout(ok, 1000));
      await route.continue();
    });
    // (not waiting for the page's load event, which waits for the data too)
    await page.goto('http://127.0.0.1:' + server.address().port + '/viewer.html', { waitUntil: 'domcontentloaded' });
    await page.waitForSelector('#loading', { state: 'visible', timeout: 5000 });
    const waiting = await page.textContent('#loading-text');
    check(/^Loading .+, [0-9.]+ MB…$/.test(waiting), 'while it loads, the indicator says what and how much: "' + waiting + '"');
    await waitReady(page, 'viewer.html from a web server');
    check(await page.isHidden('#loading'), 'and is gone once the scene is in');
    await page.unroute('**/viewer/data/*.js');
    const served = await canvasStats(page);
    check(served.covered > 0.2, 'served, the canvas is not blank either');
  } finally {
    server.close();
  }
  check(consoleErrors.length === 0, 'no console errors' + (consoleErrors.length ? ': ' + consoleErrors.join(' | ') : ''));
} finally {
  await browser.close();
  rmSync(profile, { recursive: true, force: true });
}
if (failures.length) {
  console.error(failures.length + ' check(s) failed');
  process.exit(1);
}
