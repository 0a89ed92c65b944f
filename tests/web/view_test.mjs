// The live view in a real browser (Debian's chromium, headless, driven by
// playwright-core) during a mission:
//   node view_test.mjs URL OUT_DIR
// 1. the page loads and goes live; frames come at 2 Hz or more;
// 2. the layers draw: the map canvas is not empty, the depth slider spans
//    the grid's layers and moving it fetches the other layer;
// 3. each vehicle's marker is where the field server says it is (the
//    pixel at its position has its colour, for a frame the page drew);
// 4. an area of high interest drawn with the mouse beside a vehicle is
//    accepted (the reply, the next frame's weights);
// 5. the next plans move into it (an area off the vehicle's plan, beside
//    it, which the gain alone would not draw it to).
// Access, over HTTPS (the certificate pinned by its public key,
// AUVMAP_VIEW_SPKI): a read-only session (AUVMAP_VIEW_VIEWER_TOKEN) sees
// the map and cannot set weights; the operator logs in on the page's form
// (AUVMAP_VIEW_TOKEN), and no token is ever in an address or readable by
// the page's script.
// Prints one JSON line of what it saw (the zone drawn, for the DDS check
// of the shell script) and exits 0, or prints the failure and exits 1.
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import path from 'node:path';

const [url, outDir] = process.argv.slice(2);
const fail = (why) => { console.error('FAIL: ' + why); process.exitCode = 1; throw new Error(why); };
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const operatorToken = process.env.AUVMAP_VIEW_TOKEN, viewerToken = process.env.AUVMAP_VIEW_VIEWER_TOKEN;
const browser = await chromium.launch({
  executablePath: process.env.AUVMAP_CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage',
         '--ignore-certificate-errors-spki-list=' + process.env.AUVMAP_VIEW_SPKI],
});
const result = {};
// Logs in on the page's form with `token`; returns the role it shows.
const logIn = async (page, token) => {
  await page.goto(url);
  await page.waitForSelector('#login:not([hidden])', { timeout: 20000 });
  await page.fill('#login-token', token);
  await page.click('#login-submit');
  await page.waitForFunction(() => document.getElementById('role').textContent !== '', null, { timeout: 20000 });
  if (page.url().includes(token)) fail('the token is in the address: ' + page.url());
  if ((await page.evaluate(() => document.cookie)) !== '') fail('the page script can read its session cookie');
  return page.textContent('#role');
};
try {
  if (!url.startsWith('https://')) fail('the live view is not on HTTPS: ' + url);
  // A read-only session: it sees the mission, cannot set weights.
  const ro = await browser.newContext();
  const viewerPage = await ro.newPage();
  if ((await logIn(viewerPage, viewerToken)) !== 'read-only') fail('the viewer token did not give a read-only session');
  await viewerPage.waitForFunction(() => window.auvmapView && window.auvmapView.frames >= 1, null, { timeout: 30000 });
  if (!(await viewerPage.isDisabled('#apply-weights'))) fail('a read-only session has the operator controls');
  const roPost = await viewerPage.evaluate(async () => {
    const r = await fetch('/api/weights', { method: 'POST', headers: { 'Content-Type': 'application/json' },
                                             body: JSON.stringify({ alpha_info: 9 }) });
    return [r.status, (await r.json()).error];
  });
  if (roPost[0] !== 403) fail('a read-only session set weights: ' + roPost);
  result.viewer_refused = roPost[1];
  await ro.close();

  const context = await browser.newContext({ viewport: { width: 1400, height: 950 } });
  const page = await context.newPage();
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  if ((await logIn(page, operatorToken)) !== 'operator') fail('the operator token did not give an operator session');

  // 1. Live, and the frame rate.
  await page.waitForFunction(() => window.auvmapView && window.auvmapView.frames >= 2, null, { timeout: 30000 });
  if ((await page.textContent('#conn')) !== 'live') fail('the page is not live: ' + (await page.textContent('#conn')));
  const f0 = await page.evaluate(() => window.auvmapView.frames);
  await sleep(5000);
  const f1 = await page.evaluate(() => window.auvmapView.frames);
  result.frames_per_s = (f1 - f0) / 5;
  if (result.frames_per_s < 2) fail('frames came at ' + result.frames_per_s + ' Hz, not 2 Hz or more');

  // 2. The layers draw; the depth slider spans the layers.
  await page.waitForFunction(() => window.auvmapView.layer !== null, null, { timeout: 20000 });
  const colours = await page.evaluate(() => {
    const c = document.getElementById('map');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const seen = new Set();
    for (let o = 0; o < d.length; o += 4 * 7) seen.add((d[o] << 16) | (d[o + 1] << 8) | d[o + 2]);
    return seen.size;
  });
  result.map_colours = colours;
  if (colours < 20) fail('the map canvas has only ' + colours + ' colours: nothing drawn');
  const cfg = await page.evaluate(() => window.auvmapView.config);
  const nz = cfg.grid.cells[2];
  if (Number(await page.getAttribute('#depth', 'max')) !== nz - 1) fail('the depth slider does not span ' + nz + ' layers');
  if (nz > 1) {
    await page.fill('#depth', String(nz - 1));
    await page.dispatchEvent('#depth', 'input');
    await page.waitForFunction((k) => window.auvmapView.layer && window.auvmapView.layer.k === k, nz - 1, { timeout: 10000 });
    await page.fill('#depth', '0');
    await page.dispatchEvent('#depth', 'input');
    await page.waitForFunction(() => window.auvmapView.layer && window.auvmapView.layer.k === 0, null, { timeout: 10000 });
  }

  // 3. Markers where the field server says the vehicles are: the server's
  // own state (fetched by the page), checked against the canvas for the
  // frame the page drew last when it is that same frame.
  let markers = null;
  for (let attempt = 0; attempt < 100 && !markers; ++attempt) {
    markers = await page.evaluate(async () => {
      const v = window.auvmapView;
      const s = await (await fetch('/api/state')).json();
      if (!v.frame || v.frame.seq !== s.seq) return null;
      const ctx = document.getElementById('map').getContext('2d');
      const out = [];
      for (const veh of s.vehicles) {
        if (!veh.position) continue;
        const [x, y] = v.toCanvas(veh.position[0], veh.position[1]);
        const px = ctx.getImageData(Math.round(x), Math.round(y), 1, 1).data;
        const hex = v.colourOf(veh.id);
        const want = [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
        out.push({ id: veh.id, at: [Math.round(x), Math.round(y)], pixel: [px[0], px[1], px[2]], want });
      }
      return out;
    });
    if (!markers) await sleep(50);
  }
  if (!markers) fail('the page never showed the frame the field server had');
  if (markers.length !== cfg.vehicles.length) fail('markers for ' + markers.length + ' of ' + cfg.vehicles.length + ' vehicles');
  for (const m of markers)
    if (m.pixel.some((c, i) => Math.abs(c - m.want[i]) > 40))
      fail('vehicle ' + m.id + ': the pixel at ' + m.at + ' is ' + m.pixel + ', not its colour ' + m.want);
  result.markers = markers.length;
  // Each vehicle's status row: its own measurement count as the frame has it.
  const rows = await page.evaluate(() => [...document.querySelectorAll('#vehicles tbody tr')].map((tr) =>
    [Number(tr.dataset.vehicle), tr.children[6].textContent, tr.children[11].textContent]));
  if (rows.length !== cfg.vehicles.length) fail('the status table has ' + rows.length + ' rows for ' + cfg.vehicles.length + ' vehicles');
  if (!rows.every((r) => /^[0-9]+$/.test(r[1]) && r[2].length > 0)) fail('status rows without counts or state: ' + JSON.stringify(rows));
  // 3a. The scenario is placed on the Earth: each row shows its vehicle's
  // latitude and longitude, the closed form's on the WGS84 ellipsoid (to
  // the table's six decimals) for the position the frame gives.
  const geo = await page.evaluate(() => {
    const v = window.auvmapView, o = v.config.geodetic_origin;
    return { o, rows: v.frame.vehicles.filter((veh) => veh.position).map((veh) => {
      const tr = document.querySelector('#vehicles tbody tr[data-vehicle="' + veh.id + '"]');
      return [veh.position, Number(tr.children[4].textContent), Number(tr.children[5].textContent)];
    }) };
  });
  if (!geo.o || geo.rows.length === 0) fail('no geodetic origin or no positioned vehicle: ' + JSON.stringify(geo));
  {
    const a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f), phi = geo.o.lat_deg * Math.PI / 180;
    const w = 1 - e2 * Math.sin(phi) ** 2, m = a * (1 - e2) / w ** 1.5, n = a / Math.sqrt(w);
    for (const [p, lat, lon] of geo.rows) {
      const want = [geo.o.lat_deg + p[0] / m * 180 / Math.PI, geo.o.lon_deg + p[1] / (n * Math.cos(phi)) * 180 / Math.PI];
      if (Math.abs(lat - want[0]) > 6e-7 || Math.abs(lon - want[1]) > 6e-7)
        fail('the table shows ' + lat + ', ' + lon + ' for ' + JSON.stringify(p) + ': the closed form gives ' + want);
    }
  }

  // 3b. The map's scale bar is a round length, and a vehicle outside the
  // map shows as a marker on its edge with how far outside it is.
  const edge = await page.evaluate(() => {
    const v = window.auvmapView, g = v.config.grid;
    const frame = JSON.parse(JSON.stringify(v.frame));
    const veh = frame.vehicles[0];
    const northEdge = g.origin_m[0] + g.cells[0] * g.spacing_m[0];
    const east = g.origin_m[1] + 0.5 * g.cells[1] * g.spacing_m[1];
    veh.position = [northEdge + 25, east, veh.position ? veh.position[2] : 3];
    const kept = v.frame;
    v.frame = frame;
    v.redraw();
    const [x] = v.toCanvas(northEdge, east);
    const px = Array.from(document.getElementById('map').getContext('2d').getImageData(Math.round(x), 10, 1, 1).data.slice(0, 3));
    const out = { outside: v.outside.slice(), bar: v.scaleBarMetres, pixel: px, want: v.colourOf(veh.id), id: veh.id };
    v.frame = kept;
    v.redraw();
    return out;
  });
  if (!(edge.outside.length === 1 && edge.outside[0].id === edge.id && Math.abs(edge.outside[0].metres - 25) < 0.5))
    fail('a vehicle 25 m north of the map: edge markers ' + JSON.stringify(edge.outside));
  const hex = (c) => [1, 3, 5].map((i) => parseInt(c.slice(i, i + 2), 16));
  if (edge.pixel.some((c, i) => Math.abs(c - hex(edge.want)[i]) > 40))
    fail('the edge marker at the top of the map is ' + edge.pixel + ', not the vehicle colour ' + edge.want);
  if (![1, 2, 5].includes(edge.bar / Math.pow(10, Math.floor(Math.log10(edge.bar)))))
    fail('the scale bar is ' + edge.bar + ' m, not a round length');
  result.edge_marker_m = edge.outside[0].metres;
  result.scale_bar_m = edge.bar;

  // 4. An area of high interest ahead of a vehicle and to one side, off its
  // current plan, drawn with the mouse.
  const choice = await page.evaluate(() => {
    const v = window.auvmapView, g = v.config.grid;
    const lo = [g.origin_m[0], g.origin_m[1]];
    const hi = [lo[0] + g.cells[0] * g.spacing_m[0], lo[1] + g.cells[1] * g.spacing_m[1]];
    // Beyond the end of the vehicle's plan and to one side: a REMUS 100
    // turns on a circle of about 20 m radius, so an area nearer and more
    // to the side than that is out of its reach for a turn or two, and the
    // page's own delay (a few simulated seconds) brings it nearer still.
    const half = 4, beyond = 5, aside = 7;
    for (const veh of v.frame.vehicles) {
      if (!veh.position || veh.plan.length < 2) continue;
      const a = veh.plan[veh.plan.length - 2], b = veh.plan[veh.plan.length - 1];
      let dn = b[0] - a[0], de = b[1] - a[1];
      const len = Math.hypot(dn, de) || 1;
      dn /= len; de /= len;
      for (const side of [1, -1]) {
        const c = [b[0] + beyond * dn - side * aside * de, b[1] + beyond * de + side * aside * dn];
        if (c[0] - half < lo[0] + 2 || c[0] + half > hi[0] - 2 || c[1] - half < lo[1] + 2 || c[1] + half > hi[1] - 2) continue;
        const inside = (p) => Math.abs(p[0] - c[0]) <= half && Math.abs(p[1] - c[1]) <= half;
        if (veh.plan.some(inside)) continue;
        const corners = [[c[0] - half, c[1] - half], [c[0] - half, c[1] + half], [c[0] + half, c[1] + half], [c[0] + half, c[1] - half]];
        return { vehicle: veh.id, centre: c, half, corners, screen: corners.map((p) => v.toCanvas(p[0], p[1])), step: v.frame.step };
      }
    }
    return null;
  });
  if (!choice) fail('no vehicle with a plan and room beside it for an area');
  const box = await page.locator('#map').boundingBox();
  const size = await page.evaluate(() => [document.getElementById('map').width, document.getElementById('map').height]);
  await page.selectOption('#zone-kind', 'high_interest');
  await page.fill('#zone-weight', '4');
  await page.click('#draw-zone');
  for (const [x, y] of choice.screen)
    await page.click('#map', { position: { x: x * box.width / size[0], y: y * box.height / size[1] }, timeout: 5000 });
  result.corners_clicked = await page.evaluate(() => (window.auvmapView.drawing || []).length);
  await page.click('#finish-zone');
  try {
    await page.waitForFunction(() => /accepted/.test(document.getElementById('message').textContent), null, { timeout: 10000 });
  } catch (e) {
    fail('the area was not accepted (' + result.corners_clicked + ' corners clicked): the page says "' +
         (await page.textContent('#message')) + '"');
  }
  const drawn = await page.evaluate(() => window.auvmapView.frame.weights);
  const zone = drawn.zones[drawn.zones.length - 1];
  if (!zone || zone.kind !== 'high_interest' || zone.polygon.length !== 4) fail('the accepted weights lack the area: ' + JSON.stringify(drawn));
  zone.polygon.forEach((p, i) => {
    if (Math.hypot(p[0] - choice.corners[i][0], p[1] - choice.corners[i][1]) > 0.5)
      fail('corner ' + i + ' landed at ' + p + ', not ' + choice.corners[i]);
  });
  result.revision = drawn.revision;
  result.zone = zone;
  result.vehicle = choice.vehicle;
  result.drawn_at_step = choice.step;
  await page.waitForFunction((r) => window.auvmapView.frame.weights.revision >= r, drawn.revision, { timeout: 10000 });
  await page.screenshot({ path: path.join(outDir, 'view.png') });

  // 5. The fleet's next plans move into the area (within 25 simulated s):
  // the vehicle nearest to it goes (it was drawn beside this one, but a
  // peer whose plan ends nearer takes it).
  const entered = await page.waitForFunction(({ c, half, step }) => {
    const f = window.auvmapView.frame;
    for (const v of f.vehicles) {
      if (v.plan_step === null || v.plan_step <= step) continue;
      if (v.plan.some((p) => Math.abs(p[0] - c[0]) <= half && Math.abs(p[1] - c[1]) <= half))
        return { vehicle: v.id, plan_step: v.plan_step };
    }
    if (f.step <= step + 25) return false;
    return { late: f.step, plans: f.vehicles.map((v) => [v.id, v.plan_step, v.plan[0], v.plan[v.plan.length - 1]]) };
  }, { c: choice.centre, half: choice.half, step: choice.step }, { timeout: 150000, polling: 100 });
  const e = await entered.jsonValue();
  if (e.late)
    fail('the plans stayed out of the area ' + JSON.stringify(choice.corners) + ' drawn at step ' + choice.step +
         ' until step ' + e.late + ': ' + JSON.stringify(e.plans));
  result.entered_by = e.vehicle;
  result.entered_at_plan_step = e.plan_step;
  if (pageErrors.length) fail('the page threw: ' + pageErrors.join('; '));
  fs.writeFileSync(path.join(outDir, 'view.json'), JSON.stringify(result) + '\n');
  console.log(JSON.stringify(result));
} catch (e) {
  if (!process.exitCode) { console.error('FAIL: ' + (e.stack || e)); process.exitCode = 1; }
} finally {
  await browser.close();
}
