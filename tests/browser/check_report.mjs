// The report of the slow-drift scenario in headless Chromium: catenary-report writes it from
// the history the drift tests wrote; the page is opened, a screenshot written, and its key
// numbers read from the DOM are checked against what the scenario, the hoist file, the
// pipeline's own output and the string's physics say (each computed here independently).
//
//   node check_report.mjs --report BIN --history DB --replay REPLAY.jsonl --source DIR --out DIR
//
// Exit 0 pass, 1 fail, 77 skip (Chromium or puppeteer-core missing and CI is not set; under
// CI=true that is a failure).
import { execFileSync } from 'node:child_process';
import { readFileSync, statSync, mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { openPage, MissingTool } from './open_page.mjs';

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
for (const key of ['report', 'history', 'replay', 'source', 'out'])
  if (!args[key]) {
    console.error(`check_report: --${key} is required`);
    process.exit(1);
  }

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures += 1;
}

mkdirSync(args.out, { recursive: true });
const html = join(args.out, 'report.html');
const png = join(args.out, 'report.png');
execFileSync(args.report, ['--history', args.history, '--out', html], { stdio: 'inherit' });

const scenario = JSON.parse(readFileSync(join(args.source, 'config/scenarios/slow-drift.json'), 'utf8'));
const hoist = JSON.parse(readFileSync(join(args.source, 'config/hoists/yaoqiao.json'), 'utf8'));

const sel = {
  trips: '#trip-count',
  ropes: '#rope-count',
  from: '#period-from',
  to: '#period-to',
  slope3: '[data-rope="3"] [data-field="b_per_trip"]',
  plot3: '#plot-b-rope-3',
  alarms: '#alarm-total',
  rate: '#alarm-rate-10min',
  baseline: '#baseline-trips',
  tension: `[data-trip="${scenario.trips.length}"] [data-field="mean_tension"]`,
};
let page;
try {
  page = await openPage({ target: html, screenshot: png, selectors: Object.values(sel) });
} catch (e) {
  if (e instanceof MissingTool) {
    console.error(`check_report: ${e.message}`);
    process.exit(process.env.CI === 'true' ? 1 : 77);
  }
  throw e;
}
const text = (k) => page.texts[sel[k]];
const number = (k) => Number.parseFloat(String(text(k)).replace('\u2212', '-'));
console.log(JSON.stringify(page.texts, null, 2));

check(statSync(png).size > 10000, `screenshot written (${png})`);
// The scenario's trips and the hoist's ropes.
check(number('trips') === scenario.trips.length, `trip count ${text('trips')} = the scenario's ${scenario.trips.length}`);
check(number('ropes') === hoist.ropes.main.count, `rope count ${text('ropes')} = the hoist file's ${hoist.ropes.main.count}`);
// Rope 3's share per trip: the scenario's drift (shares sum to 4, so b_3 = b_30 + i d_3 exactly),
// within 15 % (the estimator's window lags and smooths).
const d3 = scenario.equalizer.drift_per_trip[2];
check(Math.abs(number('slope3') - d3) <= 0.15 * Math.abs(d3), `rope 3's b per trip ${text('slope3')} ~ the scenario's ${d3}`);
// The commissioning baseline: the first three trips.
check(text('baseline') === '1, 2, 3', `baseline trips ${text('baseline')}`);

// The resonance b drawn on rope 3's plot: f1(b) = 2 f_rot by bisection on the exact
// travelling-string frequency f1 = (P/rho - c^2) / (2 L sqrt(P/rho)), P = b P_A, with P_A the
// newest trip's measured tension at cruise (the trip table; the forecast takes the newest trip
// of each load) and c the hoist file's cruise speed.
const pa = number('tension') * 1000;
const rho = hoist.ropes.main.density_kg_per_m, L = hoist.geometry.catenary_length_m, R = hoist.geometry.wheel_radius_m;
const c = hoist.standard_trip.cruise_speed_m_per_s;
const f1 = (b) => { const v2 = (b * pa) / rho; return (v2 - c * c) / (2 * L * Math.sqrt(v2)); };
const target = (2 * c) / (2 * Math.PI * R);
let lo = 0.3, hi = 1.5;
for (let i = 0; i < 60; ++i) { const mid = (lo + hi) / 2; if (f1(mid) < target) lo = mid; else hi = mid; }
const drawn = /resonance b ([0-9.]+): f1 = 2 f_rot/.exec(text('plot3') ?? '');
check(drawn && Math.abs(Number(drawn[1]) - lo) < 0.002, `rope 3's resonance b ${drawn && drawn[1]} ~ ${lo.toFixed(4)} (f1 = 2 f_rot)`);

// The alarms raised in the period, counted from the pipeline's own output.
const from = Number.parseFloat(readFileSync(html, 'utf8').match(/id="period-from" data-t="([0-9.]+)"/)[1]);
const to = Number.parseFloat(readFileSync(html, 'utf8').match(/id="period-to" data-t="([0-9.]+)"/)[1]);
let raised = 0;
for (const line of readFileSync(args.replay, 'utf8').split('\n')) {
  if (!line.includes('event/alarm')) continue;
  const rec = JSON.parse(line);
  if (!rec.topic.endsWith('/event/alarm')) continue;
  const e = JSON.parse(rec.payload);
  if (e.t >= from && e.t <= to && e.to === 'unack_active' && e.cause === 'condition' && e.from !== 'unack_active') raised += 1;
}
check(number('alarms') === raised, `alarms raised ${text('alarms')} = ${raised} in the pipeline's output`);
const rate = (raised / ((to - from) / 600)).toFixed(2);
check(text('rate') === rate, `alarms per 10 min ${text('rate')} = ${rate}`);

console.log(`${failures ? 'FAILED' : 'passed'}: ${failures} failed check(s)`);
process.exit(failures ? 1 : 0);
