// The compare report in a real browser: renders a small comparison and a three-scene corpus with
// live povray, opens report.html and summary.html in Debian's chromium (headless, driven by
// puppeteer-core), switches views, zooms, pans, sorts and filters, and checks what is shown.
// usage: node report_test.js SOLIDRAY_BINARY OUT_DIR
// Fails (never skips) when chromium, puppeteer-core or povray is missing: `tools/dev` installs them.
'use strict';
const assert = require('node:assert/strict');
const fs = require('node:fs');
const path = require('node:path');
const {spawnSync} = require('node:child_process');

const [solidray, outDir] = process.argv.slice(2);
if (!solidray || !outDir) {
  console.error('usage: node report_test.js SOLIDRAY_BINARY OUT_DIR');
  process.exit(2);
}
const source = path.resolve(__dirname, '..', '..');
const chromium = process.env.CHROMIUM || '/usr/bin/chromium';

let puppeteer;
try {
  puppeteer = require('puppeteer-core');
} catch (e) {
  console.error(`FAIL: puppeteer-core is not installed in ${__dirname} (tools/dev runs npm ci there): ${e.message}`);
  process.exit(1);
}
if (!fs.existsSync(chromium)) {
  console.error(`FAIL: no chromium at ${chromium} (tools/dev installs Debian's chromium)`);
  process.exit(1);
}

// Runs solidray; the exit codes it may end with are given (4: the images differ).
function run(args, allowed) {
  const r = spawnSync(solidray, args, {encoding: 'utf8'});
  if (!allowed.includes(r.status)) {
    console.error(r.stdout, r.stderr);
    throw new Error(`solidray ${args.join(' ')} exited ${r.status}`);
  }
  return r;
}

const compareDir = path.join(outDir, 'compare');
const corpusDir = path.join(outDir, 'corpus');
fs.rmSync(outDir, {recursive: true, force: true});
// Jittered AA on both sides: edge pixels differ, so there are worst pixels to mark.
run(['compare', path.join(__dirname, 'corpus', 'c_boxes.pov'), '--width', '96', '--height', '72', '--threads', '2',
     '--aa', '0.3', '--jitter', '1', '--min-ssim', '0.5', '--quiet', '--out', compareDir], [0, 4]);
run(['compare', '--corpus', path.join(__dirname, 'corpus'), '--width', '48', '--height', '36', '--out', corpusDir], [0]);
const metrics = JSON.parse(fs.readFileSync(path.join(compareDir, 'metrics.json'), 'utf8'));
assert.ok(metrics.worst.length > 0, 'the jittered comparison has differing pixels');

// The colour at canvas position (x, y) of the canvas matched by `selector`.
async function canvasPixel(page, selector, x, y) {
  return page.$eval(selector, (c, x, y) => [...c.getContext('2d').getImageData(x, y, 1, 1).data.slice(0, 3)], x, y);
}
async function centrePixel(page, selector) {
  const size = await page.$eval(selector, c => [c.width, c.height]);
  return canvasPixel(page, selector, Math.floor(size[0] / 2), Math.floor(size[1] / 2));
}
const largestDifference = (a, b) => Math.max(...a.map((v, i) => Math.abs(v - b[i])));

async function checkReport(browser) {
  const page = await browser.newPage();
  await page.setViewport({width: 1400, height: 1000, deviceScaleFactor: 1});
  const errors = [];
  page.on('pageerror', e => errors.push(e.message));
  await page.goto('file://' + path.join(compareDir, 'report.html'));
  await page.waitForSelector('body[data-ready="yes"]', {timeout: 20000});

  // The page lists the worst pixels of metrics.json, both command lines, warnings and the logs.
  const listed = await page.$$eval('#worst li', items => items.length);
  assert.equal(listed, metrics.worst.length);
  const commands = await page.$eval('#povray-command', e => e.textContent);
  assert.match(commands, /\+W96 \+H72/);
  assert.match(await page.$eval('#solidray-command', e => e.textContent), /^solidray render .* --aa 0\.3 .*--jitter 1/);
  // The scene's #warning, as each renderer reported it.
  for (const list of ['#povray-warnings', '#solidray-warnings'])
    assert.match(await page.$eval(list, e => e.textContent), /report test warning/, list);
  for (const href of ['povray.log', 'solidray.log', 'metrics.json']) {
    assert.equal(await page.$$eval(`a[href="${href}"]`, a => a.length), 1, href);
    assert.ok(fs.existsSync(path.join(compareDir, href)), href);
  }

  // Side by side: three panes in step. Going to the worst pixel centres every pane on it at 16×.
  assert.equal(await page.$eval('body', b => b.dataset.view), 'side');
  await page.click('#worst li:first-child a');
  assert.equal(await page.$eval('#zoom-label', e => e.textContent), '16×');
  const panes = s => `#side .pane[data-shows="${s}"] canvas`;
  assert.equal(await page.$eval(panes('povray'), c => c.dataset.zoom), '16');
  const pov = await centrePixel(page, panes('povray'));
  const ours = await centrePixel(page, panes('solidray'));
  const heat = await centrePixel(page, panes('heat'));
  // The pixel shown is the worst one: its two values differ by the error metrics.json gives it.
  assert.equal(largestDifference(pov, ours), Math.round(metrics.worst[0].error), `shown ${pov} vs ${ours}`);
  // The heat map's colour there is the colour bar's at that error.
  const level = Math.min(32, Math.round(metrics.worst[0].error));
  const bar = await page.$eval('#scale-bar', (img, column) => {
    const c = document.createElement('canvas');
    c.width = img.naturalWidth; c.height = img.naturalHeight;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    return [...g.getImageData(column, 0, 1, 1).data.slice(0, 3)];
  }, level * 10 + 5);
  assert.deepEqual(heat, bar, `heat ${heat} vs colour bar ${bar} at ${level}/255`);
  assert.notDeepEqual(heat, [0, 0, 0]);

  // The marks: a ring just outside the worst pixel, gone when the marks are turned off.
  const size = await page.$eval(panes('heat'), c => [c.width, c.height]);
  const cy = Math.floor(size[1] / 2);
  // The left edge of the centred pixel (the viewer rounds its origin to whole device pixels).
  const left = Math.round(size[0] / 2 - 16 * 0.5);
  assert.deepEqual(await canvasPixel(page, panes('heat'), left - 3, cy), [0, 255, 255], 'ring of worst pixel 1');
  await page.keyboard.press('m');
  assert.notDeepEqual(await canvasPixel(page, panes('heat'), left - 3, cy), [0, 255, 255], 'marks off');
  await page.keyboard.press('m');

  // Flip: one pane, POV-Ray first; each flip shows the other renderer at the same place.
  await page.click('[data-view="flip"]');
  assert.equal(await page.$eval('body', b => b.dataset.view), 'flip');
  assert.equal(await page.$eval('#side', e => getComputedStyle(e).display), 'none');
  assert.equal(await page.$eval('#single', e => e.dataset.shows), 'povray');
  assert.deepEqual(await centrePixel(page, '#single canvas'), pov);
  await page.keyboard.press('f');
  assert.equal(await page.$eval('#single', e => e.dataset.shows), 'solidray');
  assert.equal(await page.$eval('#single figcaption', e => e.textContent), 'solidray');
  assert.deepEqual(await centrePixel(page, '#single canvas'), ours);

  // Blink: the pane alternates by itself.
  await page.click('[data-view="blink"]');
  const seen = [];
  for (let i = 0; i < 8; i++) {
    seen.push(await page.$eval('#single', e => e.dataset.shows));
    await new Promise(r => setTimeout(r, 250));
  }
  const changes = seen.filter((s, i) => i > 0 && s !== seen[i - 1]).length;
  assert.ok(changes >= 2 && seen.includes('povray') && seen.includes('solidray'), `blink showed ${seen}`);

  // Heat map: the single pane shows the difference, and blinking has stopped.
  await page.keyboard.press('h');
  assert.equal(await page.$eval('#single', e => e.dataset.shows), 'heat');
  assert.deepEqual(await centrePixel(page, '#single canvas'), heat);
  await new Promise(r => setTimeout(r, 800));
  assert.equal(await page.$eval('#single', e => e.dataset.shows), 'heat');

  // Zoom steps, true pixels and fit.
  await page.click('#zoom-in');
  assert.equal(await page.$eval('#single canvas', c => c.dataset.zoom), '24');
  await page.click('#zoom-out');
  await page.click('#zoom-out');
  assert.equal(await page.$eval('#zoom-label', e => e.textContent), '12×');
  await page.keyboard.press('1');
  assert.equal(await page.$eval('#single canvas', c => c.dataset.zoom), '1');
  await page.click('#zoom-fit');
  assert.match(await page.$eval('#zoom-label', e => e.textContent), /^fit /);

  // Panning in step: drag one side-by-side pane; every pane's centre then shows the pixel the
  // readout reports for the point under the cursor (marks off, so that no ring covers it).
  await page.keyboard.press('m');
  await page.keyboard.press('s');
  await page.keyboard.press('+');
  await page.keyboard.press('+');
  const box = await (await page.$(panes('povray'))).boundingBox();
  const mx = box.x + box.width / 2, my = box.y + box.height / 2;
  await page.mouse.move(mx, my);
  await page.mouse.down();
  await page.mouse.move(mx - 37, my - 21, {steps: 4});
  await page.mouse.up();
  await page.mouse.move(mx, my);
  const readout = await page.$eval('#readout', e => e.textContent);
  const numbers = readout.match(/POV-Ray (\d+) (\d+) (\d+) .* solidray (\d+) (\d+) (\d+)/);
  assert.ok(numbers, `readout: ${readout}`);
  const read = numbers.slice(1).map(Number);
  assert.deepEqual(await canvasPixel(page, panes('povray'), Math.floor(box.width / 2), Math.floor(box.height / 2)), read.slice(0, 3));
  const sbox = await (await page.$(panes('solidray'))).boundingBox();
  assert.deepEqual(await canvasPixel(page, panes('solidray'), Math.floor(sbox.width / 2), Math.floor(sbox.height / 2)), read.slice(3));

  assert.deepEqual(errors, [], 'no script errors');
  await page.close();
}

async function checkCorpus(browser) {
  const page = await browser.newPage();
  const errors = [];
  page.on('pageerror', e => errors.push(e.message));
  await page.goto('file://' + path.join(corpusDir, 'summary.html'));
  await page.waitForSelector('body[data-ready="yes"]', {timeout: 20000});
  const visible = () => page.$$eval('#scenes tbody tr:not([hidden]) td:first-child', tds => tds.map(t => t.textContent));
  assert.deepEqual(await visible(), ['a_sphere.pov', 'b_broken.pov', 'c_boxes.pov']);
  assert.equal(await page.$eval('#shown-count', e => e.textContent), '3 of 3 scenes');

  // Sorting: by scene name descending (second click), then by seconds ascending.
  const head = n => `#scenes thead th:nth-child(${n}) button`;
  await page.click(head(1));
  await page.click(head(1));
  assert.equal(await page.$eval('#scenes thead th:nth-child(1)', th => th.getAttribute('aria-sort')), 'descending');
  assert.deepEqual(await visible(), ['c_boxes.pov', 'b_broken.pov', 'a_sphere.pov']);
  await page.click(head(4));
  const seconds = await page.$$eval('#scenes tbody tr td:nth-child(4)', tds => tds.map(t => Number(t.dataset.sort)));
  assert.deepEqual(seconds, [...seconds].sort((a, b) => a - b));
  assert.equal(await page.$eval('#scenes thead th:nth-child(1)', th => th.getAttribute('aria-sort')), null);

  // Filtering by text, by outcome, and from the counts table.
  await page.type('#filter', 'broken');
  assert.deepEqual(await visible(), ['b_broken.pov']);
  assert.equal(await page.$eval('#shown-count', e => e.textContent), '1 of 3 scenes');
  await page.$eval('#filter', e => { e.value = ''; e.dispatchEvent(new Event('input')); });
  await page.select('#outcome-filter', 'error');
  assert.deepEqual(await visible(), ['b_broken.pov']);
  await page.click('#counts a[data-outcome="matched"]');
  const matched = await visible();
  assert.ok(matched.length >= 1 && !matched.includes('b_broken.pov'), `matched: ${matched}`);

  // A compared scene links to its report, which exists.
  const href = await page.$eval('#scenes a[href$="report.html"]', a => a.getAttribute('href'));
  assert.ok(fs.existsSync(path.join(corpusDir, href)), href);
  // The corpus runs each compare with --json: solidray's warnings still reach the report.
  await page.click('#counts a[data-outcome="matched"]');
  await Promise.all([page.waitForNavigation(), page.click('#scenes a[href="c_boxes/report.html"]')]);
  await page.waitForSelector('body[data-ready="yes"]', {timeout: 20000});
  assert.match(await page.$eval('#solidray-warnings', e => e.textContent), /c_boxes\.pov:13:1: warning: report test warning/);
  assert.match(await page.$eval('#povray-warnings', e => e.textContent), /report test warning/);
  assert.deepEqual(errors, [], 'no script errors');
  await page.close();
}

(async () => {
  const browser = await puppeteer.launch({executablePath: chromium, headless: true,
                                          args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage', '--force-color-profile=srgb']});
  try {
    await checkReport(browser);
    await checkCorpus(browser);
  } finally {
    await browser.close();
  }
  console.log('PASS: report.html and summary.html behave in chromium');
})().catch(e => {
  console.error('FAIL:', e);
  process.exit(1);
});
