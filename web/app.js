// catenary-web's page: reads /api/state once, then follows /api/events (server-sent events),
// draws the views with Debian's Chart.js and sends the operators' commands (docs/web.md).
'use strict';

const S = {
  hoist: null, topics: {}, history: {}, views: null, events: [], session: null,
  mqttConnected: false, charts: {}, view: 'alarms', historyS: 600, serverOffsetS: 0,
};

// ---------- helpers ----------
const $ = (id) => document.getElementById(id);
function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k === 'class') e.className = v; else if (k === 'text') e.textContent = v; else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}
function fmt(v, digits = 2) { return (typeof v === 'number' && isFinite(v)) ? v.toFixed(digits) : '–'; }
function withUnit(v, unit, digits = 2) {
  if (typeof v !== 'number' || !isFinite(v)) return '–';
  return unit ? `${v.toFixed(digits)} ${unit}` : v.toFixed(digits);
}
function timeText(t) {
  if (typeof t !== 'number' || !isFinite(t)) return '–';
  const d = new Date(t * 1000);
  const today = new Date().toDateString() === d.toDateString();
  return today ? d.toLocaleTimeString(undefined, { hour12: false }) : d.toLocaleString(undefined, { hour12: false });
}
function nowS() { return Date.now() / 1000 + S.serverOffsetS; }

async function api(path, body) {
  const opts = { credentials: 'same-origin', headers: {} };
  if (body !== undefined) {
    opts.method = 'POST';
    opts.headers['Content-Type'] = 'application/json';
    if (S.session && S.session.csrf_token) opts.headers['X-CSRF-Token'] = S.session.csrf_token;
    opts.body = JSON.stringify(body);
  }
  const r = await fetch(path, opts);
  let j = null;
  try { j = await r.json(); } catch (e) { j = { error: `HTTP ${r.status}` }; }
  return { status: r.status, body: j };
}

// A Chart.js plugin: shaded b bands and vertical markers given in options.plugins.bands.
const bandsPlugin = {
  id: 'bands',
  beforeDatasetsDraw(chart, args, opts) {
    const x = chart.scales.x, area = chart.chartArea;
    if (!x || !opts || !opts.items) return;
    const ctx = chart.ctx;
    ctx.save();
    for (const b of opts.items) {
      if (!(isFinite(b.from) && isFinite(b.to))) continue;
      const x0 = x.getPixelForValue(b.from), x1 = x.getPixelForValue(b.to);
      ctx.fillStyle = b.color || 'rgba(255, 193, 7, 0.25)';
      if (x1 - x0 < 2) ctx.fillRect(x0 - 1, area.top, 2, area.bottom - area.top);
      else ctx.fillRect(x0, area.top, x1 - x0, area.bottom - area.top);
    }
    ctx.restore();
  },
};
Chart.register(bandsPlugin);
Chart.defaults.animation = false;
Chart.defaults.font.size = 12;
Chart.defaults.maintainAspectRatio = false;

const COLORS = ['#1565c0', '#c62828', '#2e7d32', '#6a1b9a', '#ef6c00', '#00838f', '#5d4037', '#ad1457'];

function chart(id, config) {
  if (S.charts[id]) {
    const c = S.charts[id];
    c.data = config.data;
    c.options = config.options;
    c.update('none');
    return c;
  }
  const canvas = $(id);
  if (!canvas) return null;
  S.charts[id] = new Chart(canvas, config);
  return S.charts[id];
}

function axis(title, extra) { return Object.assign({ type: 'linear', title: { display: true, text: title } }, extra || {}); }
function hline(label, y, x0, x1, color, dash) {
  return { label, data: [{ x: x0, y }, { x: x1, y }], borderColor: color, borderDash: dash || [6, 4], borderWidth: 1.5,
           pointRadius: 0, showLine: true, fill: false };
}

// ---------- state ----------
function mergeHistory(points) {
  for (const [name, list] of Object.entries(points || {})) {
    const s = S.history[name] || (S.history[name] = []);
    for (const p of list) {
      if (s.length && p[0] < s[s.length - 1][0]) s.length = 0;
      s.push(p);
    }
    const cut = s.length ? s[s.length - 1][0] - S.historyS : 0;
    while (s.length && s[0][0] < cut) s.shift();
  }
}

function applyUpdate(u) {
  if (u.t) S.serverOffsetS = u.t - Date.now() / 1000;
  for (const [k, v] of Object.entries(u.topics || {})) S.topics[k] = v;
  if (u.history) mergeHistory(u.history);
  if (u.views) S.views = u.views;
  if (u.events) for (const e of u.events) { S.events.push(e); if (S.events.length > 100) S.events.shift(); }
  if (u.mqtt) S.mqttConnected = !!u.mqtt.connected;
  render();
}

function alarms() {
  const out = [];
  for (const [k, v] of Object.entries(S.topics)) if (k.startsWith('alarm/')) out.push([k.slice(6), v]);
  const rank = { unack_active: 0, ack_active: 1, rtn_unack: 2, shelved: 3, suppressed: 4, normal: 5 };
  const sev = { critical: 0, alarm: 1, warning: 2, none: 3 };
  out.sort((a, b) => (rank[a[1].state] ?? 9) - (rank[b[1].state] ?? 9) || (sev[a[1].severity] ?? 9) - (sev[b[1].severity] ?? 9) ||
                     a[0].localeCompare(b[0]));
  return out;
}

// ---------- header, session ----------
function renderHeader() {
  const st = S.topics['status'];
  const d = $('daemon-status');
  if (st) {
    d.textContent = `catenaryd ${st.version || ''}: ${st.state}`;
    d.className = 'badge ' + (st.state === 'online' ? 'ok' : 'bad');
  } else { d.textContent = 'catenaryd: no status'; d.className = 'badge bad'; }
  const m = $('mqtt-status');
  m.textContent = S.mqttConnected ? 'broker: connected' : 'broker: not connected';
  m.className = 'badge ' + (S.mqttConnected ? 'ok' : 'bad');
  const r = S.topics['estimate/rotation'];
  $('rotation-status').textContent = r ? `winder ${r.state || '?'}, ${withUnit(r.speed_m_per_s, 'm/s')}, f_rot ${withUnit(r.rotation_hz, 'Hz', 3)}` : 'winder: no estimate';
  const act = alarms().filter(([, a]) => a.active);
  const unack = act.filter(([, a]) => !a.acked).length;
  const s = $('alarm-summary');
  s.textContent = `${act.length} active alarms, ${unack} unacknowledged`;
  s.className = 'badge ' + (unack ? 'bad' : act.length ? 'warn' : 'ok');
}

function renderSession() {
  const s = S.session || {};
  $('read-only').hidden = !s.read_only;
  $('login-form').hidden = !!(s.read_only || s.user);
  $('session-user').hidden = !s.user;
  $('logout-button').hidden = !s.user;
  $('session-user').textContent = s.user ? `operator: ${s.user}` : '';
}

// ---------- alarms view ----------
function canCommand() { return S.session && S.session.user && !S.session.read_only; }

async function sendCommand(name, alarm, extra) {
  const reply = $('command-reply');
  reply.textContent = `${name} ${alarm}: sending…`;
  reply.className = '';
  const r = await api('/api/' + name, Object.assign({ alarm }, extra || {}));
  if (r.status === 200 && r.body.reply) {
    const ok = r.body.reply.ok;
    reply.textContent = `${name} ${alarm}: ` + (ok ? `done (by ${r.body.reply.by})` : `refused by catenaryd: ${r.body.reply.reason}`);
    reply.className = ok ? 'ok' : 'bad';
  } else {
    reply.textContent = `${name} ${alarm}: ${r.body.error || 'HTTP ' + r.status}`;
    reply.className = 'bad';
    if (r.status === 401) refreshSession();
  }
}

function renderAlarms() {
  const tbody = $('alarm-table').tBodies[0];
  const rows = alarms();
  const keep = new Set(rows.map(([k]) => k));
  for (const tr of [...tbody.rows]) if (!keep.has(tr.dataset.alarm)) tr.remove();
  const commands = canCommand();
  rows.forEach(([key, a], i) => {
    let tr = tbody.querySelector(`tr[data-alarm="${CSS.escape(key)}"]`);
    if (!tr) {
      tr = el('tr', { 'data-alarm': key });
      for (let c = 0; c < 9; ++c) tr.append(el('td'));
      tr.cells[3].className = 'num'; tr.cells[4].className = 'num'; tr.cells[2].className = 'sev';
      tr.cells[8].className = 'actions';
      tr.cells[6].className = 'when';
    }
    if (tbody.rows[i] !== tr) tbody.insertBefore(tr, tbody.rows[i] || null);
    tr.className = `${a.state} sev-${a.severity}`;
    tr.dataset.state = a.state;
    tr.dataset.active = String(!!a.active);
    tr.dataset.ackedBy = a.acked_by || '';
    const cells = tr.cells;
    cells[0].textContent = key;
    cells[1].textContent = a.state + (a.suppressed && a.suppressed_reason ? ` (${a.suppressed_reason})` : '') +
                           (a.shelved ? ` until ${timeText(a.shelved_until)}${a.shelved_by ? ' by ' + a.shelved_by : ''}` : '');
    cells[2].textContent = a.severity;
    cells[3].textContent = withUnit(a.value, a.unit, a.unit === '' ? 0 : 2);
    cells[4].textContent = withUnit(a.limit, a.unit, a.unit === '' ? 0 : 1);
    cells[5].textContent = a.message || '';
    cells[6].textContent = timeText(a.since);
    cells[7].textContent = a.acked_by || '';
    const sig = `${commands}|${a.state}|${a.shelved}`;
    if (cells[8].dataset.sig !== sig) {
      cells[8].dataset.sig = sig;
      cells[8].replaceChildren();
      const ack = el('button', { type: 'button', class: 'ack', text: 'Ack', title: 'acknowledge' });
      ack.disabled = !commands || !(a.state === 'unack_active' || a.state === 'rtn_unack');
      ack.addEventListener('click', () => sendCommand('alarm/ack', key));
      const dur = el('select', { class: 'shelve-duration', 'aria-label': 'shelve for' });
      for (const [s, t] of [[900, '15 min'], [3600, '1 h'], [4 * 3600, '4 h'], [8 * 3600, '8 h']]) dur.append(el('option', { value: String(s), text: t }));
      dur.disabled = !commands;
      const shelve = el('button', { type: 'button', class: 'shelve', text: a.shelved ? 'Unshelve' : 'Shelve' });
      shelve.disabled = !commands;
      shelve.addEventListener('click', () => a.shelved ? sendCommand('alarm/unshelve', key)
                                                        : sendCommand('alarm/shelve', key, { duration_s: Number(dur.value) }));
      cells[8].append(ack, ' ', a.shelved ? '' : dur, ' ', shelve);
    }
  });
}

function renderDaemon() {
  const st = S.topics['status'] || {};
  const h = S.topics['estimate/health'] || {};
  const dl = $('daemon-details');
  dl.replaceChildren();
  const add = (list, k, v) => list.append(el('dt', { text: k }), el('dd', { text: v }));
  add(dl, 'state', st.state || 'no status');
  add(dl, 'version', st.version || '–');
  add(dl, 'online since', timeText(st.since));
  add(dl, 'topic prefix', S.prefix || '');
  const hc = $('health-counters');
  hc.replaceChildren();
  add(hc, 'messages', String(h.messages ?? '–'));
  add(hc, 'accepted samples', String(h.accepted_samples ?? '–'));
  add(hc, 'rejected', h.rejected ? Object.entries(h.rejected).map(([k, v]) => `${k} ${v}`).join(', ') || 'none' : '–');
  add(hc, 'sequence / time gaps', `${h.seq_gaps ?? '–'} / ${h.time_gaps ?? '–'}`);
  add(hc, 'predictions applied', String(h.predictions_applied ?? '–'));
  const ul = $('health-problems');
  ul.replaceChildren();
  for (const p of h.problems || []) ul.append(el('li', { text: `${p.channel}: ${p.problem}` }));
  if (!(h.problems || []).length) ul.append(el('li', { text: h.t ? 'every required stream healthy' : 'no health estimate yet' }));
  const ev = $('event-list');
  ev.replaceChildren();
  for (const e of S.events.filter((x) => x.topic === 'event/alarm').slice(-8).reverse()) {
    const p = e.payload;
    ev.append(el('li', { text: `${timeText(p.t)} ${p.type}/${p.subject}: ${p.from} → ${p.to} (${p.cause}${p.by ? ', ' + p.by : ''})` }));
  }
}

// ---------- per-catenary grids ----------
function ensureCells(gridId, prefix) {
  const grid = $(gridId);
  const n = S.hoist ? S.hoist.ropes : 0;
  if (grid.childElementCount === n) return;
  grid.replaceChildren();
  grid.classList.toggle('cols-3', n > 4);
  for (let k = 1; k <= n; ++k) {
    grid.append(el('div', { class: 'cell', id: `${prefix}-catenary-${k}` },
      el('div', { class: 'note', id: `${prefix}-note-${k}` }),
      el('div', { class: 'chart' }, el('canvas', { id: `${prefix}-chart-${k}` }))));
  }
}

function renderResonance() {
  ensureCells('resonance-grid', 'resonance');
  for (const v of (S.views && S.views.resonance) || []) {
    const k = v.catenary;
    const cell = $(`resonance-catenary-${k}`);
    if (!cell) continue;
    if (!v.valid) { $(`resonance-note-${k}`).textContent = `catenary ${k}#: ${v.reason || 'no estimate'}`; continue; }
    const [lo, hi] = v.range;
    const f1 = v.b.map((b, i) => ({ x: b, y: v.f1_hz[i] }));
    const f2 = v.b.map((b, i) => ({ x: b, y: v.f2_hz[i] }));
    const ds = [
      { label: 'f1 (Hz)', data: f1, borderColor: COLORS[0], pointRadius: 0, showLine: true, borderWidth: 2 },
      { label: 'f2 (Hz)', data: f2, borderColor: COLORS[2], pointRadius: 0, showLine: true, borderWidth: 2 },
    ];
    for (const e of v.excitation) ds.push(hline(`${e.order}·f_rot = ${e.hz.toFixed(3)} Hz`, e.hz, lo, hi, COLORS[(e.order + 2) % COLORS.length]));
    ds.push({ label: 'present', data: [{ x: v.present.b, y: v.present.f1_hz }, { x: v.present.b, y: v.present.f2_hz }],
              borderColor: '#000', backgroundColor: '#ffca28', pointRadius: 6, pointStyle: 'rectRot', showLine: false });
    if (v.crossings.length)
      ds.push({ label: 'f_n = m·f_rot', data: v.crossings.map((c) => ({ x: c.b, y: c.hz })), borderColor: '#c62828',
                backgroundColor: '#c62828', pointRadius: 4, pointStyle: 'crossRot', showLine: false });
    cell.dataset.t = String(v.t);
    cell.dataset.presentB = String(v.present.b);
    cell.dataset.presentF1Hz = String(v.present.f1_hz);
    const near = v.crossings.map((c) => `f${c.mode} = ${c.order}·f_rot at b = ${c.b.toFixed(3)}`).join('; ');
    $(`resonance-note-${k}`).textContent = `catenary ${k}#: b = ${fmt(v.present.b, 3)} (band ${fmt(v.band[0], 3)}–${fmt(v.band[1], 3)}), ` +
      `f1 = ${fmt(v.present.f1_hz, 3)} Hz, f2 = ${fmt(v.present.f2_hz, 3)} Hz${near ? '; ' + near : ''}`;
    chart(`resonance-chart-${k}`, {
      type: 'scatter', data: { datasets: ds },
      options: {
        scales: { x: axis('imbalance b = T_k / mean (1)', { min: lo, max: hi }), y: axis('frequency (Hz)', { min: 0 }) },
        plugins: { legend: { position: 'right', labels: { boxWidth: 12 } }, bands: { items: [{ from: v.band[0], to: v.band[1] }] },
                   title: { display: true, text: `catenary ${k}#` } },
      },
    });
  }
}

function renderAmplitude() {
  ensureCells('amplitude-grid', 'amplitude');
  const hoist = S.hoist || {};
  for (const a of (S.views && S.views.amplitude) || []) {
    const k = a.catenary;
    if (!$(`amplitude-catenary-${k}`)) continue;
    const note = $(`amplitude-note-${k}`);
    const c = a.curve;
    if (!c) { note.textContent = `catenary ${k}#: ${a.reason || (a.computing ? 'computing the curve…' : 'no curve yet')}`; }
    const pts = c ? c.points.filter((p) => p.ok).map((p) => ({ x: p.b, y: p.max_amplitude_mm })) : [];
    const lo = a.range ? a.range[0] : (pts.length ? pts[0].x : 0.9);
    const hi = a.range ? a.range[1] : (pts.length ? pts[pts.length - 1].x : 1.1);
    const ds = [{ label: 'model max (mm)', data: pts, borderColor: COLORS[0], pointRadius: 2, showLine: true, borderWidth: 2 }];
    const lim = a.limits || {};
    if (typeof lim.warning === 'number') ds.push(hline(`warning ${lim.warning} mm`, lim.warning, lo, hi, '#b26a00'));
    if (typeof lim.alarm === 'number') ds.push(hline(`alarm ${lim.alarm} mm`, lim.alarm, lo, hi, '#c62828'));
    // Below 0 the neighbour's prediction alone reaches the collision share: drawn at 0.
    if (typeof a.collision_limit_mm === 'number')
      ds.push(hline(a.collision_limit_mm > 0 ? `collision ${fmt(a.collision_limit_mm, 0)} mm` : `collision: ${a.collision_neighbour}# alone`,
                    Math.max(0, a.collision_limit_mm), lo, hi, '#6a1b9a', [2, 3]));
    if (a.prediction && typeof a.prediction.max_amplitude_mm === 'number')
      ds.push({ label: 'catenaryd (mm)', data: [{ x: a.prediction.imbalance_at_max, y: a.prediction.max_amplitude_mm }],
                borderColor: '#000', backgroundColor: '#ffca28', pointRadius: 6, pointStyle: 'rectRot', showLine: false });
    const bands = [];
    if (a.band && isFinite(a.band[0])) bands.push({ from: a.band[0], to: a.band[1] });
    if (typeof a.b_now === 'number') bands.push({ from: a.b_now, to: a.b_now, color: 'rgba(0,0,0,0.6)' });
    if (c) {
      const max = pts.reduce((m, p) => (p.y > m.y ? p : m), { x: NaN, y: -1 });
      note.textContent = `catenary ${k}#: b = ${fmt(a.b_now, 3)}, band ${a.band ? fmt(a.band[0], 3) + '–' + fmt(a.band[1], 3) : '–'}; ` +
        `curve max ${fmt(max.y, 1)} mm at b = ${fmt(max.x, 3)}; computed ${timeText(c.computed)} in ${fmt(c.took_s, 1)} s` +
        (c.current ? '' : ' for an earlier state') + (c.ok ? '' : `; ${c.message}`) +
        (typeof a.collision_limit_mm === 'number' ? `; collision limit with ${a.collision_neighbour}#: ` +
          `${a.collision_share_pct} % of ${fmt(hoist.clear_spacing_mm, 0)} mm less its prediction` : '');
    }
    chart(`amplitude-chart-${k}`, {
      type: 'scatter', data: { datasets: ds },
      options: {
        scales: { x: axis('imbalance b = T_k / mean (1)', { min: lo, max: hi }), y: axis('midspan amplitude (mm)', { min: 0 }) },
        plugins: { legend: { position: 'right', labels: { boxWidth: 12 } }, bands: { items: bands },
                   title: { display: true, text: `catenary ${k}#` } },
      },
    });
  }
}

// ---------- tension ----------
function traceDatasets(prefix, names, labelOf) {
  const now = nowS();
  return names.map((name, i) => ({
    label: labelOf(name), data: (S.history[prefix + name] || []).map((p) => ({ x: p[0] - now, y: p[1] })),
    borderColor: COLORS[i % COLORS.length], pointRadius: 0, showLine: true, borderWidth: 1.5,
  }));
}

function renderTension() {
  const t = S.topics['estimate/tension'];
  const n = S.hoist ? S.hoist.ropes : 0;
  const lim = (S.hoist && S.hoist.limits && S.hoist.limits.imbalance) || {};
  const ropes = (t && t.ropes) || [];
  const labels = ropes.map((r) => `rope ${r.rope}#`);
  const ds = [
    { type: 'bar', label: 'band of the last minutes (b min–max)', data: ropes.map((r) => [r.imbalance_min, r.imbalance_max]),
      backgroundColor: 'rgba(21,101,192,0.35)', borderColor: COLORS[0], borderWidth: 1 },
    { type: 'line', label: 'b now', data: ropes.map((r) => r.imbalance), borderColor: '#000', backgroundColor: '#ffca28',
      pointRadius: 7, pointStyle: 'rectRot', showLine: false },
  ];
  for (const [name, pct, color] of [['warning', lim.warning, '#b26a00'], ['alarm', lim.alarm, '#c62828']]) {
    if (typeof pct !== 'number') continue;
    for (const sign of [1, -1])
      ds.push({ type: 'line', label: sign > 0 ? `imbalance ${name} ±${pct} %` : '', data: ropes.map(() => 1 + sign * pct / 100),
                borderColor: color, borderDash: [6, 4], pointRadius: 0, borderWidth: 1.5 });
  }
  chart('tension-chart', {
    type: 'bar', data: { labels, datasets: ds },
    options: { scales: { y: { title: { display: true, text: 'b = T_k / mean (1)' }, suggestedMin: 0.8, suggestedMax: 1.2 },
                         x: { title: { display: true, text: t ? `mean tension ${withUnit(t.mean_tension_n / 1000, 'kN', 1)}, load ${t.load || '?'}` : 'no tension estimate' } } },
               plugins: { legend: { labels: { filter: (i) => i.text !== '' } } } },
  });
  const names = []; for (let k = 1; k <= n; ++k) names.push(`rope-${k}`);
  chart('tension-trace', {
    type: 'scatter', data: { datasets: traceDatasets('b/', names, (s) => `b ${s.replace('rope-', 'rope ')}#`) },
    options: { scales: { x: axis('time from now (s)', { max: 0 }), y: axis('b (1)') } },
  });
  const rt = $('rope-table').tBodies[0];
  rt.replaceChildren();
  for (const r of ropes)
    rt.append(el('tr', {}, el('td', { text: `${r.rope}#` }), el('td', { class: 'num', text: fmt(r.tension_n / 1000, 1) }),
      el('td', { class: 'num', text: fmt(r.imbalance, 3) }), el('td', { class: 'num', text: `${fmt(r.imbalance_min, 3)}–${fmt(r.imbalance_max, 3)}` })));
  $('equalizer-reason').textContent = t ? (t.equalizer_valid ? 'equalisation judged over the end-stop window' : `not judged: ${t.equalizer_reason || '?'}`) : '';
  const ct = $('cylinder-table').tBodies[0];
  ct.replaceChildren();
  for (const c of (t && t.cylinders) || []) {
    const alarm = S.topics[`alarm/equalizer/cylinder-${c.cylinder}`];
    const state = !c.decidable ? 'undecided' : c.stopped_equalising ? 'NOT equalising (end stop)' : 'equalising';
    ct.append(el('tr', {}, el('td', { text: `${c.cylinder}#` }), el('td', { text: state + (alarm && alarm.active ? ' – alarm' : '') }),
      el('td', { class: 'num', text: fmt(c.elasticity, 3) }), el('td', { class: 'num', text: fmt(c.correlation, 3) })));
  }
}

// ---------- grooves ----------
function renderGrooves() {
  const n = S.hoist ? S.hoist.ropes : 0;
  const grooves = []; for (let k = 1; k <= n; ++k) grooves.push(`sheave-${k}`); grooves.push('drum');
  const est = grooves.map((g) => S.topics[`estimate/groove/${g}`]);
  const labels = grooves.map((g) => g === 'drum' ? 'drum' : `sheave ${g.slice(7)}#`);
  const orders = new Set();
  for (const e of est) for (const h of (e && e.harmonics) || []) orders.add(h.n);
  const ds = [...orders].sort((a, b) => a - b).map((m, i) => ({
    type: 'bar', label: `harmonic ${m} (mm)`, backgroundColor: COLORS[(i + 1) % COLORS.length],
    data: est.map((e) => { const h = ((e && e.harmonics) || []).find((x) => x.n === m); return h ? h.amplitude_mm : null; }),
  }));
  ds.unshift({ type: 'bar', label: 'deflection amplitude (mm)', backgroundColor: 'rgba(0,0,0,0.55)',
               data: est.map((e) => (e ? e.deflection_amplitude_mm : null)) });
  const limit = (S.hoist && S.hoist.groove_deflection_limit_mm) || (est[0] && est[0].limit_mm);
  if (typeof limit === 'number')
    ds.push({ type: 'line', label: `deflection limit ${limit} mm`, data: grooves.map(() => limit), borderColor: '#c62828',
              borderDash: [6, 4], pointRadius: 0, borderWidth: 2 });
  chart('groove-chart', { type: 'bar', data: { labels, datasets: ds },
    options: { scales: { y: { title: { display: true, text: 'amplitude (mm)' }, min: 0 }, x: { title: { display: true, text: 'groove' } } } } });
  const trace = traceDatasets('deflection_mm/', grooves, (g) => g === 'drum' ? 'drum (mm)' : `sheave ${g.slice(7)}# (mm)`);
  if (typeof limit === 'number') trace.push(hline(`limit ${limit} mm`, limit, -S.historyS, 0, '#c62828'));
  chart('groove-trace', { type: 'scatter', data: { datasets: trace },
    options: { scales: { x: axis('time from now (s)', { max: 0, min: -S.historyS }), y: axis('deflection amplitude (mm)', { min: 0 }) } } });
}

// ---------- history ----------
// The trip history (GET /api/history): b per rope and a_2 per groove against the trip number,
// the forecast after the newest trip. Fetched when the view opens and at most every 5 s.
let historyFetchedS = 0;
async function renderHistory() {
  historyFetchedS = Date.now() / 1000;
  const r = await api('/api/history');
  const box = $('history-state');
  const body = $('history-body');
  if (r.status !== 200 || !r.body.available) {
    box.textContent = `No history: ${r.body.reason || r.body.error || 'not available'}.`;
    body.hidden = true;
    return;
  }
  const h = r.body;
  const trips = h.trips || [];
  box.textContent = `${trips.length} trips (${trips.length ? `${trips[0].id}–${trips[trips.length - 1].id}` : 'none'}), ` +
    `baseline trips ${(h.baseline || []).join(', ') || 'none'}; ${h.file}`;
  body.hidden = false;
  const x0 = trips.length ? trips[0].id : 0, x1 = trips.length ? trips[trips.length - 1].id : 1;
  const ropes = new Set(); const grooves = new Set();
  for (const t of trips) { for (const p of t.ropes) ropes.add(p.rope); for (const g of t.grooves) grooves.add(g.wheel); }
  const forecast = h.forecast && h.forecast.ropes ? h.forecast.ropes : [];

  // b per trip, the regulation's band and each rope's resonance b ahead.
  const bds = [...ropes].sort((a, b) => a - b).map((k, i) => ({
    label: `rope ${k}#`, borderColor: COLORS[i % COLORS.length], showLine: true, pointRadius: 3, borderWidth: 1.5,
    data: trips.map((t) => { const p = t.ropes.find((q) => q.rope === k); return p && typeof p.b_mean === 'number' ? { x: t.id, y: p.b_mean } : null; })
      .filter((p) => p),
  }));
  const lim = forecast.find((f) => typeof f.limit_b === 'number');
  const limPct = lim ? Math.abs(lim.limit_b - 1) * 100 : 10;
  bds.push(hline(`limit ±${fmt(limPct, 1)} %`, 1 + limPct / 100, x0, x1, '#c62828'));
  bds.push(hline('', 1 - limPct / 100, x0, x1, '#c62828'));
  for (const f of forecast)
    if (typeof f.resonance_b === 'number') bds.push(hline(`rope ${f.rope}# resonance b ${fmt(f.resonance_b, 3)}`, f.resonance_b, x0, x1, '#6a1b9a', [2, 3]));
  chart('history-b-chart', { type: 'scatter', data: { datasets: bds },
    options: { scales: { x: axis('trip (number)'), y: axis('b = T_k / mean T (1)') },
               plugins: { legend: { labels: { filter: (i) => i.text !== '' } } } } });

  // a_2 per groove per trip against the groove deflection limit.
  const gds = [...grooves].sort().map((g, i) => ({
    label: g === 'drum' ? 'drum a2 (mm)' : `sheave ${g.slice(7)}# a2 (mm)`, borderColor: COLORS[i % COLORS.length], showLine: true,
    pointRadius: 3, borderWidth: 1.5,
    data: trips.map((t) => { const w = t.grooves.find((q) => q.wheel === g); return w && typeof w.a2_mm === 'number' ? { x: t.id, y: w.a2_mm } : null; })
      .filter((p) => p),
  }));
  let glimit = null;
  for (const t of trips) for (const w of t.grooves) if (typeof w.limit_mm === 'number') glimit = w.limit_mm;
  if (glimit === null && S.hoist) glimit = S.hoist.groove_deflection_limit_mm;
  if (typeof glimit === 'number') gds.push(hline(`groove limit ${glimit} mm`, glimit, x0, x1, '#c62828'));
  chart('history-a2-chart', { type: 'scatter', data: { datasets: gds },
    options: { scales: { x: axis('trip (number)'), y: axis('2nd harmonic amplitude (mm)', { min: 0 }) } } });

  const fb = $('history-forecast').tBodies[0];
  fb.replaceChildren();
  for (const f of forecast) {
    const warn = typeof f.trips_to_resonance === 'number' && typeof h.warn_trips === 'number' && f.trips_to_resonance <= h.warn_trips;
    const td = (field, text) => el('td', { class: 'num', 'data-field': field, text });
    fb.append(el('tr', { 'data-rope': String(f.rope), class: warn ? 'warn' : '' }, el('td', { text: `${f.rope}#` }),
      td('b', fmt(f.b, 3)), td('b_per_trip', fmt(f.b_per_trip, 4)), td('resonance_b', fmt(f.resonance_b, 3)),
      el('td', { text: f.resonance || '–' }),
      td('trips_to_resonance', typeof f.trips_to_resonance === 'number' ? `${fmt(f.trips_to_resonance, 1)} ± ${fmt(f.trips_to_resonance_sigma, 1)}` : '–'),
      td('hours_to_resonance', fmt(f.hours_to_resonance, 2)), td('trips_to_limit', fmt(f.trips_to_limit, 1)),
      el('td', { text: (warn ? 'forecast warning; ' : '') + (f.reason || '') })));
  }
  const tb = $('history-table').tBodies[0];
  tb.replaceChildren();
  for (const t of trips) {
    const bs = t.ropes.map((p) => fmt(p.b_mean, 3)).join(' / ');
    const ds = t.ropes.map((p) => (typeof p.d_b === 'number' ? (p.d_b >= 0 ? '+' : '') + fmt(p.d_b, 3) : '–')).join(' / ');
    tb.append(el('tr', { 'data-trip': String(t.id) }, el('td', { text: String(t.id) }), el('td', { text: timeText(t.end_t) }),
      el('td', { text: t.direction || '–' }), el('td', { text: t.load || '–' }), el('td', { class: 'num', text: fmt(t.cruise_speed_m_per_s, 2) }),
      el('td', { class: 'num', text: bs }), el('td', { class: 'num', text: ds }), el('td', { text: (t.alarms_raised || []).join(', ') || '–' })));
  }
}

// ---------- views ----------
function showView(name) {
  if (!$(`view-${name}`)) name = 'alarms';
  S.view = name;
  for (const s of document.querySelectorAll('section.view')) s.hidden = s.id !== `view-${name}`;
  for (const a of document.querySelectorAll('#views-nav a')) a.classList.toggle('active', a.dataset.view === name);
  if (name === 'history') renderHistory();
  render();
}

let renderPending = false;
function render() {
  if (renderPending) return;
  renderPending = true;
  requestAnimationFrame(() => {
    renderPending = false;
    renderHeader();
    renderSession();
    renderAlarms();
    renderDaemon();
    // The charts of the visible view only (a hidden canvas has no size).
    if (S.view === 'resonance') renderResonance();
    if (S.view === 'amplitude') renderAmplitude();
    if (S.view === 'tension') renderTension();
    if (S.view === 'grooves') renderGrooves();
    if (S.view === 'history' && Date.now() / 1000 - historyFetchedS > 5) renderHistory();
    document.body.dataset.updated = String(Date.now());
  });
}

async function refreshSession() {
  const r = await api('/api/session');
  if (r.status === 200) S.session = r.body;
  render();
}

async function loadState() {
  const r = await api('/api/state');
  if (r.status !== 200) return false;
  const s = r.body;
  S.hoist = s.hoist; S.prefix = s.prefix; S.topics = s.topics || {}; S.history = {}; S.historyS = s.history_s || 600;
  mergeHistory(s.history); S.views = s.views; S.events = s.events || []; S.mqttConnected = s.mqtt && s.mqtt.connected;
  $('hoist-name').textContent = `${s.hoist.name} (${s.hoist.ropes} ropes)`;
  return true;
}

function follow() {
  const es = new EventSource('/api/events');
  es.addEventListener('update', (e) => { try { applyUpdate(JSON.parse(e.data)); } catch (err) { console.error(err); } });
  es.addEventListener('error', () => {
    // The browser reconnects by itself; the state is read anew when it does.
    es.addEventListener('open', () => loadState().then(render), { once: true });
  });
}

async function start() {
  $('login-form').addEventListener('submit', async (ev) => {
    ev.preventDefault();
    $('login-error').textContent = '';
    $('login-button').disabled = true;
    const r = await api('/api/login', { user: $('login-user').value, password: $('login-password').value });
    $('login-button').disabled = false;
    $('login-password').value = '';
    if (r.status === 200) { S.session = r.body; render(); } else $('login-error').textContent = r.body.error || `HTTP ${r.status}`;
  });
  $('logout-button').addEventListener('click', async () => { await api('/api/logout', {}); refreshSession(); });
  window.addEventListener('hashchange', () => showView(location.hash.slice(1)));
  await refreshSession();
  await loadState();
  showView(location.hash.slice(1) || 'alarms');
  follow();
}

start();
