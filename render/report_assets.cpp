// The style and scripts of the compare pages (render/report_html.cpp): plain CSS and JavaScript,
// inline in each page, so that a report opens anywhere without a network or a library.

namespace solidray {

extern const char* const kReportStyle;
extern const char* const kCompareScript;
extern const char* const kCorpusScript;

const char* const kReportStyle = R"css(
body{font-family:system-ui,sans-serif;margin:1em 2em;color:#222;background:#fafafa}
h1{margin:.2em 0}.path{color:#666;margin:0 0 .8em}
.pass{color:#080}.fail{color:#b00}
table{border-collapse:collapse}td,th{padding:2px 10px;text-align:left;vertical-align:top}
th{font-weight:600}pre{background:#eee;padding:.5em;white-space:pre-wrap;word-break:break-all}
#toolbar{display:flex;flex-wrap:wrap;gap:1.2em;align-items:center;margin-bottom:.5em}
#toolbar button{margin:0 1px;padding:2px 8px}#toolbar button.on{background:#246;color:#fff}
#zoom-label{display:inline-block;min-width:3.5em;text-align:center}
.panes{display:flex;gap:8px}.pane{margin:0;flex:1;min-width:0}
.pane canvas{display:block;width:100%;height:100%;background:#444;cursor:grab;image-rendering:pixelated}
#side .pane canvas{height:min(60vh,calc((100vw - 6em)/3*0.75))}#single canvas{height:70vh}
figcaption{text-align:center;font-size:90%;padding:2px}
body[data-view="side"] #single-wrap,body:not([data-view="side"]) #side{display:none}
#scale{display:flex;align-items:center;gap:.5em;margin:.4em 0}#scale img{height:14px;width:330px;image-rendering:pixelated}
.note{color:#666;font-size:90%}#readout{font-family:ui-monospace,monospace;min-height:1.3em}
.columns{display:flex;flex-wrap:wrap;gap:3em}#worst ol{columns:2 13em;column-gap:2em}
#filters{margin:.5em 0}#scenes th button{border:0;background:none;font:inherit;font-weight:600;cursor:pointer;padding:0}
#scenes th[aria-sort="ascending"] button::after{content:" \25B2"}#scenes th[aria-sort="descending"] button::after{content:" \25BC"}
#scenes tbody tr:nth-child(even){background:#f0f0f0}
.outcome.matched{color:#080}.outcome.differs{color:#b60}.outcome.crash,.outcome.timeout,.outcome.error{color:#b00}
)css";

// The viewer of report.html. State: the view (side by side, flip, blink, heat map), what the single
// pane shows, the zoom (device pixels per image pixel, or fit) and the image point at the panes'
// centre; every pane draws from the same state, so they stay in step.
const char* const kCompareScript = R"js(
'use strict';
const W = REPORT.width, H = REPORT.height;
const images = {povray: document.getElementById('img-povray'), solidray: document.getElementById('img-solidray'),
                heat: document.getElementById('img-heat')};
const names = {povray: 'POV-Ray', solidray: 'solidray', heat: 'difference (heat map)'};
const steps = [0.25, 0.5, 1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64];
const state = {view: 'side', shows: 'povray', fit: true, zoom: 1, cx: W / 2, cy: H / 2, marks: true, blink: null};
const single = document.getElementById('single');
const panes = () => state.view === 'side' ? [...document.querySelectorAll('#side .pane')] : [single];
let pixels = null;  // each image's RGBA, for the readout

function readPixels() {
  pixels = {};
  for (const key of Object.keys(images)) {
    const c = document.createElement('canvas');
    c.width = W; c.height = H;
    const g = c.getContext('2d');
    g.drawImage(images[key], 0, 0);
    pixels[key] = g.getImageData(0, 0, W, H).data;
  }
}

// The zoom a pane draws at: the chosen step, or the largest that shows the whole picture.
function zoomFor(canvas) {
  return state.fit ? Math.min(canvas.width / W, canvas.height / H) : state.zoom;
}

// Canvas position of image point (x, y); offsets are whole device pixels so pixels stay crisp.
function origin(canvas, z) {
  return {x: Math.round(canvas.width / 2 - state.cx * z), y: Math.round(canvas.height / 2 - state.cy * z)};
}

function drawMarks(g, o, z) {
  g.setTransform(1, 0, 0, 1, 0, 0);
  g.lineWidth = 2;
  g.font = '12px sans-serif';
  REPORT.worst.forEach((p, i) => {
    const x = o.x + p.x * z, y = o.y + p.y * z, s = Math.max(z, 1);
    // The ring lies outside the pixel, which stays visible as it is.
    g.strokeStyle = i === 0 ? '#0ff' : '#f0f';
    if (z >= 4) g.strokeRect(x - 2.5, y - 2.5, s + 5, s + 5);
    else { g.beginPath(); g.arc(x + s / 2, y + s / 2, 6, 0, 2 * Math.PI); g.stroke(); }
    g.fillStyle = g.strokeStyle;
    g.fillText(String(i + 1), x + s + 4, y - 3);
  });
}

function drawPane(pane) {
  const canvas = pane.querySelector('canvas');
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(canvas.clientWidth * dpr)), h = Math.max(1, Math.round(canvas.clientHeight * dpr));
  if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
  const key = pane === single ? state.shows : pane.dataset.shows;
  pane.dataset.shows = key;
  pane.querySelector('figcaption').textContent = names[key];
  const g = canvas.getContext('2d');
  g.setTransform(1, 0, 0, 1, 0, 0);
  g.clearRect(0, 0, w, h);
  const z = zoomFor(canvas), o = origin(canvas, z);
  g.imageSmoothingEnabled = false;
  g.setTransform(z, 0, 0, z, o.x, o.y);
  g.drawImage(images[key], 0, 0);
  if (state.marks) drawMarks(g, o, z);
  canvas.dataset.zoom = z;
}

function draw() {
  document.body.dataset.view = state.view;
  for (const b of document.querySelectorAll('[data-view]')) b.classList.toggle('on', b.dataset.view === state.view);
  for (const pane of panes()) drawPane(pane);
  const z = zoomFor(panes()[0].querySelector('canvas'));
  document.getElementById('zoom-label').textContent = (state.fit ? 'fit ' : '') + (z >= 1 ? z.toFixed(z % 1 ? 1 : 0) : z.toFixed(2)) + '×';
}

function setView(view) {
  if (state.blink) { clearInterval(state.blink); state.blink = null; }
  if (view === 'flip' && state.view === 'flip') state.shows = state.shows === 'povray' ? 'solidray' : 'povray';
  else if (view === 'flip' || view === 'blink') { if (state.shows === 'heat') state.shows = 'povray'; }
  else if (view === 'heat') state.shows = 'heat';
  state.view = view;
  if (view === 'blink')
    state.blink = setInterval(() => { state.shows = state.shows === 'povray' ? 'solidray' : 'povray'; draw(); }, 600);
  draw();
}

function setZoom(z, anchor) {
  const canvas = panes()[0].querySelector('canvas');
  const old = zoomFor(canvas);
  z = Math.min(64, Math.max(0.25, z));
  if (anchor) {  // keep the image point under the cursor where it is
    const ix = state.cx + (anchor.x - canvas.width / 2) / old, iy = state.cy + (anchor.y - canvas.height / 2) / old;
    state.cx = ix - (anchor.x - canvas.width / 2) / z;
    state.cy = iy - (anchor.y - canvas.height / 2) / z;
  }
  state.fit = false;
  state.zoom = z;
  draw();
}

function step(direction) {
  const z = zoomFor(panes()[0].querySelector('canvas'));
  const next = direction > 0 ? steps.find(s => s > z + 1e-9) : [...steps].reverse().find(s => s < z - 1e-9);
  return next === undefined ? z : next;
}

function fit() { state.fit = true; state.cx = W / 2; state.cy = H / 2; draw(); }

// Centres the panes on a pixel at 16× at least.
function goTo(x, y) {
  state.zoom = Math.max(16, zoomFor(panes()[0].querySelector('canvas')));
  state.cx = x + 0.5; state.cy = y + 0.5;
  state.fit = false;
  draw();
}

function canvasPoint(canvas, event) {
  const r = canvas.getBoundingClientRect(), dpr = canvas.width / r.width;
  return {x: (event.clientX - r.left) * dpr, y: (event.clientY - r.top) * dpr};
}

function readout(canvas, event) {
  const p = canvasPoint(canvas, event), z = zoomFor(canvas), o = origin(canvas, z);
  const x = Math.floor((p.x - o.x) / z), y = Math.floor((p.y - o.y) / z);
  const out = document.getElementById('readout');
  if (!pixels || x < 0 || y < 0 || x >= W || y >= H) { out.textContent = ''; return; }
  const i = 4 * (y * W + x), rgb = k => [0, 1, 2].map(c => pixels[k][i + c]);
  const a = rgb('povray'), b = rgb('solidray');
  const d = Math.max(...[0, 1, 2].map(c => Math.abs(a[c] - b[c])));
  out.textContent = `(${x}, ${y})  POV-Ray ${a.join(' ')}  ·  solidray ${b.join(' ')}  ·  largest difference ${d}/255`;
}

function attach(canvas) {
  let drag = null;
  canvas.addEventListener('pointerdown', e => { drag = {x: e.clientX, y: e.clientY}; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener('pointerup', () => { drag = null; });
  canvas.addEventListener('pointermove', e => {
    readout(canvas, e);
    if (!drag) return;
    const z = zoomFor(canvas) / (canvas.width / canvas.getBoundingClientRect().width);
    state.cx -= (e.clientX - drag.x) / z; state.cy -= (e.clientY - drag.y) / z;
    drag = {x: e.clientX, y: e.clientY};
    state.fit = false; state.zoom = zoomFor(canvas);
    draw();
  });
  canvas.addEventListener('wheel', e => { e.preventDefault(); setZoom(step(e.deltaY < 0 ? 1 : -1), canvasPoint(canvas, e)); },
                          {passive: false});
}

document.querySelectorAll('[data-view]').forEach(b => b.addEventListener('click', () => setView(b.dataset.view)));
document.getElementById('zoom-in').onclick = () => setZoom(step(1));
document.getElementById('zoom-out').onclick = () => setZoom(step(-1));
document.getElementById('zoom-fit').onclick = fit;
document.getElementById('zoom-1').onclick = () => setZoom(1);
document.getElementById('marks').onchange = e => { state.marks = e.target.checked; draw(); };
document.querySelectorAll('#worst a').forEach(a => a.addEventListener('click', e => {
  e.preventDefault();
  const p = REPORT.worst[Number(a.dataset.index)];
  goTo(p.x, p.y);
}));
document.addEventListener('keydown', e => {
  if (e.target.tagName === 'INPUT' || e.ctrlKey || e.metaKey || e.altKey) return;
  const pan = 40 / zoomFor(panes()[0].querySelector('canvas'));
  const keys = {s: () => setView('side'), f: () => setView('flip'), ' ': () => setView('flip'), b: () => setView('blink'),
                h: () => setView('heat'), '+': () => setZoom(step(1)), '=': () => setZoom(step(1)),
                '-': () => setZoom(step(-1)), '0': fit, '1': () => setZoom(1),
                m: () => { const m = document.getElementById('marks'); m.checked = !m.checked; m.onchange({target: m}); },
                ArrowLeft: () => { state.cx -= pan; draw(); }, ArrowRight: () => { state.cx += pan; draw(); },
                ArrowUp: () => { state.cy -= pan; draw(); }, ArrowDown: () => { state.cy += pan; draw(); }};
  if (keys[e.key]) { e.preventDefault(); keys[e.key](); }
});
document.querySelectorAll('canvas').forEach(attach);
window.addEventListener('resize', draw);
Promise.all(Object.values(images).map(im => im.decode())).then(() => {
  readPixels();
  draw();
  document.body.dataset.ready = 'yes';
});
)js";

// summary.html: the scene table sorts by any column (click its head; again to reverse) and
// filters by text and outcome; the outcome counts above it set the outcome filter.
const char* const kCorpusScript = R"js(
'use strict';
const table = document.getElementById('scenes');
const body = table.tBodies[0];
const rows = [...body.rows];
const filter = document.getElementById('filter'), outcome = document.getElementById('outcome-filter');

function sortBy(th) {
  const column = th.cellIndex, numeric = th.dataset.type === 'number';
  const ascending = th.getAttribute('aria-sort') !== 'ascending';
  for (const other of table.tHead.rows[0].cells) other.removeAttribute('aria-sort');
  th.setAttribute('aria-sort', ascending ? 'ascending' : 'descending');
  const key = r => r.cells[column].dataset.sort;
  const compare = numeric ? (a, b) => Number(key(a)) - Number(key(b)) : (a, b) => key(a).localeCompare(key(b));
  rows.sort((a, b) => (ascending ? 1 : -1) * compare(a, b));
  for (const r of rows) body.appendChild(r);
}

function applyFilter() {
  const text = filter.value.trim().toLowerCase(), wanted = outcome.value;
  let shown = 0;
  for (const r of rows) {
    const visible = (!wanted || r.dataset.outcome === wanted) && (!text || r.textContent.toLowerCase().includes(text));
    r.hidden = !visible;
    shown += visible;
  }
  document.getElementById('shown-count').textContent = `${shown} of ${rows.length} scenes`;
}

for (const th of table.tHead.rows[0].cells) th.querySelector('button').addEventListener('click', () => sortBy(th));
filter.addEventListener('input', applyFilter);
outcome.addEventListener('change', applyFilter);
document.querySelectorAll('#counts a').forEach(a => a.addEventListener('click', e => {
  e.preventDefault();
  outcome.value = a.dataset.outcome;
  applyFilter();
}));
applyFilter();
document.body.dataset.ready = 'yes';
)js";

}  // namespace solidray
