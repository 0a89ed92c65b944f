// The auvmap live view: frames over Server-Sent Events, map layers as
// float32 depth slices, operator weights and areas posted back as JSON.
// Plain script, no build step. window.auvmapView exposes the state and the
// map's coordinate transform (tests and the curious use them).
'use strict';
(function () {
  // Access is by the session cookie of the login exchange (the token goes
  // in a POST body once, never in an address).
  const $ = (id) => document.getElementById(id);
  const palette = ['#f97316', '#22c55e', '#a855f7', '#06b6d4', '#eab308', '#ec4899', '#84cc16', '#f43f5e'];

  const view = {
    config: null, frame: null, frames: 0, layer: null, flow: null, role: null,
    drawing: null, toCanvas: null, toWorld: null,
  };
  window.auvmapView = view;

  const map = $('map'), mctx = map.getContext('2d');
  const curves = $('curves'), cctx = curves.getContext('2d');
  const off = document.createElement('canvas'), octx = off.getContext('2d');

  function fmt(x, d) { return x === null || x === undefined || Number.isNaN(x) ? '-' : Number(x).toFixed(d); }
  function clock(s) {
    if (s === null || s === undefined) return '-';
    const m = Math.floor(s / 60), r = Math.round(s - 60 * m);
    return m + ':' + String(r).padStart(2, '0');
  }
  function message(text, error) {
    const m = $('message');
    m.textContent = text;
    m.className = error ? 'error' : '';
  }

  // Grid geometry: north (i) up, east (j) right, square metres kept square.
  function setupGeometry() {
    const g = view.config.grid;
    const [nx, ny] = g.cells, [dx, dy] = g.spacing_m, [n0, e0] = g.origin_m;
    const north = nx * dx, east = ny * dy;
    const scale = Math.min(640 / east, 640 / north);
    map.width = Math.round(east * scale);
    map.height = Math.round(north * scale);
    off.width = ny;
    off.height = nx;
    view.toCanvas = (n, e) => [(e - e0) * scale, map.height - (n - n0) * scale];
    view.toWorld = (x, y) => [n0 + (map.height - y) / scale, e0 + x / scale];
    view.pixelsPerMetre = scale;
    $('scale').textContent = 'cells ' + dx + ' m (north) x ' + dy + ' m (east) x ' + g.spacing_m[2] + ' m (down); ' +
      nx + ' x ' + ny + ' x ' + g.cells[2] + ' cells, ' + north + ' m x ' + east + ' m';
    const depth = $('depth');
    depth.max = String(g.cells[2] - 1);
    depth.value = String(Math.min(g.cells[2] - 1, Number(depth.value)));
    updateDepthLabel();
  }
  function updateDepthLabel() {
    const g = view.config.grid, k = Number($('depth').value);
    const z = g.origin_m[2] + (k + 0.5) * g.spacing_m[2];
    $('depth-label').textContent = 'k = ' + k + ' (' + z.toFixed(1) + ' m)';
  }

  function selectedLayer() { return document.querySelector('input[name=layer]:checked').value; }

  async function fetchSlice(name, k) {
    const r = await fetch('/api/layer?name=' + name + '&k=' + k);
    if (!r.ok) throw new Error((await r.json()).error);
    return { values: new Float32Array(await r.arrayBuffer()), version: Number(r.headers.get('X-Layers-Version')) };
  }

  // Colour ramps: information share 0..1 (dark blue to yellow), values
  // blue-white-red over the slice's range.
  function infoColour(s) {
    const t = Math.max(0, Math.min(1, s));
    return [Math.round(20 + 230 * t), Math.round(30 + 200 * t), Math.round(90 + 40 * (1 - t))];
  }
  function valueColour(v, lo, hi) {
    const t = hi > lo ? Math.max(0, Math.min(1, (v - lo) / (hi - lo))) : 0.5;
    if (t < 0.5) { const u = t / 0.5; return [Math.round(40 + 215 * u), Math.round(80 + 175 * u), 255]; }
    const u = (t - 0.5) / 0.5; return [255, Math.round(255 - 200 * u), Math.round(255 - 215 * u)];
  }

  let fetching = false, wanted = null;
  async function refreshLayer(force) {
    if (!view.config || !view.frame) return;
    const k = Number($('depth').value), name = selectedLayer();
    const key = name + '/' + k + '/' + view.frame.layers_version;
    if (!force && view.layer && view.layer.key === key) return;
    if (fetching) { wanted = true; return; }
    fetching = true;
    try {
      const [nx, ny] = view.config.grid.cells;
      const rref = view.config.r_ref;
      let values, lo = 0, hi = 1, colour;
      if (name === 'information') {
        const v = await fetchSlice('variance', k);
        values = v.values.map((x) => Math.min(1 / x, 1 / rref) * rref);
        colour = infoColour;
      } else {
        const v = await fetchSlice(name, k);
        values = v.values;
        lo = Infinity; hi = -Infinity;
        for (const x of values) { if (x < lo) lo = x; if (x > hi) hi = x; }
        colour = (x) => valueColour(x, lo, hi);
      }
      const img = octx.createImageData(ny, nx);
      for (let i = 0; i < nx; ++i) {
        for (let j = 0; j < ny; ++j) {
          const c = colour(values[i + nx * j]);
          const o = 4 * ((nx - 1 - i) * ny + j);
          img.data[o] = c[0]; img.data[o + 1] = c[1]; img.data[o + 2] = c[2]; img.data[o + 3] = 255;
        }
      }
      octx.putImageData(img, 0, 0);
      view.layer = { key, name, k, lo, hi };
      if (!view.flow || view.flow.k !== k || view.frame.layers_version - view.flow.version >= 10) {
        const f = await fetchSlice('flow', k);
        view.flow = { k, version: view.frame.layers_version, north: f.values.subarray(0, nx * ny), east: f.values.subarray(nx * ny) };
      }
    } catch (e) {
      message(String(e.message || e), true);
    } finally {
      fetching = false;
    }
    draw();
    if (wanted) { wanted = null; refreshLayer(false); }
  }

  // Streamlines of the horizontal flow in the depth layer: from seeds every
  // few cells, a second-order walk along the velocity, both ways.
  function drawStreamlines() {
    if (!view.flow) return;
    const g = view.config.grid, [nx, ny] = g.cells, [dx, dy] = g.spacing_m, [n0, e0] = g.origin_m;
    const at = (n, e) => {
      const i = Math.floor((n - n0) / dx), j = Math.floor((e - e0) / dy);
      if (i < 0 || j < 0 || i >= nx || j >= ny) return null;
      return [view.flow.north[i + nx * j], view.flow.east[i + nx * j]];
    };
    let vmax = 0;
    for (let c = 0; c < nx * ny; ++c) vmax = Math.max(vmax, Math.hypot(view.flow.north[c], view.flow.east[c]));
    if (!(vmax > 1e-9)) return;
    const step = 0.5 * Math.min(dx, dy) / vmax;  // seconds per half cell at the fastest
    const seedEvery = Math.max(2, Math.round(Math.max(nx, ny) / 16));
    mctx.save();
    mctx.strokeStyle = 'rgba(255,255,255,0.55)';
    mctx.lineWidth = 1;
    for (let i = seedEvery / 2; i < nx; i += seedEvery) {
      for (let j = seedEvery / 2; j < ny; j += seedEvery) {
        for (const dir of [1, -1]) {
          let n = n0 + (i + 0.5) * dx, e = e0 + (j + 0.5) * dy;
          mctx.beginPath();
          mctx.moveTo(...view.toCanvas(n, e));
          for (let s = 0; s < 40; ++s) {
            const u1 = at(n, e); if (!u1) break;
            const u2 = at(n + 0.5 * dir * step * u1[0], e + 0.5 * dir * step * u1[1]); if (!u2) break;
            n += dir * step * u2[0]; e += dir * step * u2[1];
            mctx.lineTo(...view.toCanvas(n, e));
          }
          mctx.stroke();
        }
      }
    }
    mctx.restore();
  }

  function drawZones() {
    const zones = (view.frame && view.frame.weights.zones) || [];
    mctx.save();
    for (const z of zones) {
      mctx.beginPath();
      z.polygon.forEach((p, idx) => { const [x, y] = view.toCanvas(p[0], p[1]); idx ? mctx.lineTo(x, y) : mctx.moveTo(x, y); });
      mctx.closePath();
      const forbidden = z.kind === 'forbidden';
      mctx.fillStyle = forbidden ? 'rgba(220,38,38,0.25)' : 'rgba(250,204,21,0.22)';
      mctx.strokeStyle = forbidden ? '#dc2626' : '#facc15';
      mctx.lineWidth = 2;
      mctx.fill();
      mctx.stroke();
    }
    if (view.drawing && view.drawing.length) {
      mctx.strokeStyle = '#fff';
      mctx.setLineDash([4, 3]);
      mctx.beginPath();
      view.drawing.forEach((p, idx) => { const [x, y] = view.toCanvas(p[0], p[1]); idx ? mctx.lineTo(x, y) : mctx.moveTo(x, y); });
      mctx.stroke();
      mctx.setLineDash([]);
      for (const p of view.drawing) { const [x, y] = view.toCanvas(p[0], p[1]); mctx.fillStyle = '#fff'; mctx.fillRect(x - 2, y - 2, 4, 4); }
    }
    mctx.restore();
  }

  function colourOf(id) {
    const ids = view.config.vehicles;
    const idx = Math.max(0, ids.indexOf(id));
    return palette[idx % palette.length];
  }

  view.colourOf = colourOf;
  view.redraw = () => draw();

  function drawVehicles() {
    const f = view.frame;
    for (const v of f.vehicles) {
      const colour = colourOf(v.id);
      if ($('show-trails').checked && v.trail.length > 1) {
        mctx.strokeStyle = colour; mctx.globalAlpha = 0.7; mctx.lineWidth = 1.5;
        mctx.beginPath();
        v.trail.forEach((p, idx) => { const [x, y] = view.toCanvas(p[0], p[1]); idx ? mctx.lineTo(x, y) : mctx.moveTo(x, y); });
        mctx.stroke(); mctx.globalAlpha = 1;
      }
      if ($('show-plans').checked && v.plan.length > 1) {
        mctx.strokeStyle = '#fff'; mctx.setLineDash([5, 4]); mctx.lineWidth = 1.5;
        mctx.beginPath();
        v.plan.forEach((p, idx) => { const [x, y] = view.toCanvas(p[0], p[1]); idx ? mctx.lineTo(x, y) : mctx.moveTo(x, y); });
        mctx.stroke(); mctx.setLineDash([]);
      }
    }
    view.outside = [];
    for (const v of f.vehicles) {
      if (!v.position) continue;
      const [x, y] = view.toCanvas(v.position[0], v.position[1]);
      if (x < 0 || y < 0 || x > map.width || y > map.height) { drawEdgeMarker(v, x, y); continue; }
      mctx.beginPath(); mctx.arc(x, y, 7, 0, 2 * Math.PI);
      mctx.fillStyle = colourOf(v.id); mctx.fill();
      mctx.lineWidth = 2; mctx.strokeStyle = '#000'; mctx.stroke();
      mctx.fillStyle = '#fff'; mctx.font = 'bold 12px system-ui'; mctx.fillText(String(v.id), x + 9, y - 8);
    }
  }

  // A vehicle outside the map: a triangle on the map's edge pointing to it,
  // with its id and how far outside it is.
  function drawEdgeMarker(v, x, y) {
    const m = 10, cx = Math.min(Math.max(x, m), map.width - m), cy = Math.min(Math.max(y, m), map.height - m);
    const angle = Math.atan2(y - cy, x - cx);
    const ex = Math.min(Math.max(x, 0), map.width), ey = Math.min(Math.max(y, 0), map.height);
    const metres = Math.hypot(x - ex, y - ey) / view.pixelsPerMetre;  // from the map's edge
    view.outside.push({ id: v.id, metres: metres });
    mctx.save(); mctx.translate(cx, cy); mctx.rotate(angle);
    mctx.beginPath(); mctx.moveTo(9, 0); mctx.lineTo(-6, -7); mctx.lineTo(-6, 7); mctx.closePath();
    mctx.fillStyle = colourOf(v.id); mctx.fill(); mctx.lineWidth = 2; mctx.strokeStyle = '#fff'; mctx.stroke();
    mctx.restore();
    const label = v.id + ': ' + metres.toFixed(0) + ' m outside';
    mctx.font = 'bold 12px system-ui';
    const w = mctx.measureText(label).width;
    const lx = Math.min(Math.max(cx - w / 2, 2), map.width - w - 2), ly = cy > map.height / 2 ? cy - 14 : cy + 22;
    mctx.fillStyle = '#000'; mctx.fillRect(lx - 2, ly - 11, w + 4, 14);
    mctx.fillStyle = '#fff'; mctx.fillText(label, lx, ly);
  }

  // A scale bar in the map's lower left corner: a round length near a
  // fifth of the map's width.
  function drawScaleBar() {
    const target = map.width / 5 / view.pixelsPerMetre;
    const p10 = Math.pow(10, Math.floor(Math.log10(target)));
    const metres = [1, 2, 5, 10].map((k) => k * p10).filter((v) => v <= target).pop() || p10;
    const px = metres * view.pixelsPerMetre, x0 = 12, y0 = map.height - 14;
    mctx.fillStyle = 'rgba(0,0,0,0.55)'; mctx.fillRect(x0 - 6, y0 - 18, px + 12 + 40, 26);
    mctx.strokeStyle = '#fff'; mctx.lineWidth = 2;
    mctx.beginPath(); mctx.moveTo(x0, y0 - 5); mctx.lineTo(x0, y0); mctx.lineTo(x0 + px, y0); mctx.lineTo(x0 + px, y0 - 5); mctx.stroke();
    mctx.fillStyle = '#fff'; mctx.font = '12px system-ui';
    mctx.fillText(metres + ' m', x0 + px + 6, y0);
    view.scaleBarMetres = metres;
  }

  function draw() {
    if (!view.config) return;
    mctx.imageSmoothingEnabled = false;
    mctx.fillStyle = '#222';
    mctx.fillRect(0, 0, map.width, map.height);
    if (view.layer) mctx.drawImage(off, 0, 0, map.width, map.height);
    if ($('show-flow').checked) drawStreamlines();
    if (view.frame) { drawZones(); drawVehicles(); }
    drawScaleBar();
    drawCurves();
  }

  // The information share (left axis, 0 to 1) and the RMSE (right axis, in
  // the field's units) over mission time, with a legend and axis titles.
  function drawCurves() {
    const f = view.frame;
    const W = curves.width, H = curves.height, left = 48, right = 58, top = 26, bottom = 36;
    const w = W - left - right, h = H - top - bottom;
    cctx.fillStyle = '#fff'; cctx.fillRect(0, 0, W, H);
    cctx.strokeStyle = '#9ca3af'; cctx.lineWidth = 1; cctx.strokeRect(left, top, w, h);
    if (!view.config) return;
    const T = view.config.duration_s, units = view.config.units || '';
    const x = (t) => left + w * t / T;
    const rmse = f ? f.curves.rmse : [];
    const rmax = Math.max(1e-9, ...rmse.map((p) => p[1]));
    const yShare = (v) => top + h * (1 - v), yRmse = (r) => top + h * (1 - r / rmax);
    const line = (pts, y, colour) => {
      if (!pts.length) return;
      cctx.strokeStyle = colour; cctx.lineWidth = 2; cctx.beginPath();
      pts.forEach((p, idx) => idx ? cctx.lineTo(x(p[0]), y(p[1])) : cctx.moveTo(x(p[0]), y(p[1])));
      cctx.stroke();
    };
    if (f) { line(f.curves.information_share, yShare, '#2563eb'); line(rmse, yRmse, '#dc2626'); }
    cctx.font = '11px system-ui'; cctx.textBaseline = 'middle';
    for (const v of [0, 0.5, 1]) {  // ticks
      cctx.fillStyle = '#2563eb'; cctx.textAlign = 'right'; cctx.fillText(v.toFixed(1), left - 4, yShare(v));
      cctx.fillStyle = '#dc2626'; cctx.textAlign = 'left'; cctx.fillText(fmt(v * rmax, 3), left + w + 4, yShare(v));
      cctx.fillStyle = '#111'; cctx.textAlign = 'center'; cctx.fillText(clock(v * T), x(v * T), top + h + 10);
    }
    cctx.textAlign = 'center';
    cctx.fillText('mission time (m:ss)', left + w / 2, H - 9);
    const vertical = (text, cx, colour) => {
      cctx.save(); cctx.translate(cx, top + h / 2); cctx.rotate(-Math.PI / 2);
      cctx.fillStyle = colour; cctx.fillText(text, 0, 0); cctx.restore();
    };
    vertical('information share', 10, '#2563eb');
    vertical('RMSE' + (units ? ' (' + units + ')' : ''), W - 8, '#dc2626');
    // The legend, above the plot.
    cctx.textAlign = 'left';
    let lx = left;
    for (const [label, colour] of [['information share of the best attainable', '#2563eb'], ['RMSE against the truth', '#dc2626']]) {
      cctx.fillStyle = colour; cctx.fillRect(lx, 9, 14, 3);
      cctx.fillStyle = '#111'; cctx.fillText(label, lx + 18, 11);
      lx += 24 + cctx.measureText(label).width;
    }
    cctx.textBaseline = 'alphabetic';
  }

  function updateTable() {
    const body = document.querySelector('#vehicles tbody');
    body.textContent = '';
    for (const v of view.frame.vehicles) {
      const tr = document.createElement('tr');
      tr.dataset.vehicle = String(v.id);
      const p = v.position || [null, null, null];
      const ll = v.lat_lon || [null, null];  // WGS84, where the mission is placed on the Earth
      // Text only: a status string comes from a DDS peer and is never markup.
      const first = document.createElement('td');
      const swatch = document.createElement('span');
      swatch.className = 'swatch';
      swatch.style.background = colourOf(v.id);
      first.append(swatch, ' ' + v.id);
      tr.appendChild(first);
      const cells = [
        fmt(p[0], 1), fmt(p[1], 1), fmt(p[2], 1), fmt(ll[0], 6), fmt(ll[1], 6), v.own ?? '-', v.peer ?? '-', v.rejected ?? '-',
        fmt(v.solve_ms_median, 1), v.last_seen_s === null ? 'never' : fmt(v.last_seen_s, 1) + ' s ago', v.state ?? '-'];
      for (const c of cells) { const td = document.createElement('td'); td.textContent = String(c); tr.appendChild(td); }
      body.appendChild(tr);
    }
  }

  function onFrame(f) {
    const first = !view.frame;
    view.frame = f;
    view.frames += 1;
    $('clock').textContent = clock(f.t_s) + ' / ' + clock(view.config.duration_s);
    $('share').textContent = (100 * f.information_share).toFixed(1) + '%';
    $('count').textContent = f.measurements;
    $('rejected').textContent = f.rejected;
    if (first) fillWeights(f.weights);
    updateTable();
    refreshLayer(false);
    draw();
  }

  function fillWeights(w) {
    $('alpha-info').value = w.alpha_info;
    $('alpha-coll').value = w.alpha_coll;
    $('alpha-zone').value = w.alpha_zone;
    $('alpha-comms').value = w.alpha_comms;
  }

  async function postWeights(body) {
    try {
      const r = await fetch('/api/weights', {
        method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
      const reply = await r.json();
      if (!r.ok) { message(reply.error, true); return null; }
      message('revision ' + reply.accepted.revision + ' accepted: the agents take it at their next plan', false);
      return reply.accepted;
    } catch (e) {
      message('the field server did not answer: ' + e, true);
      return null;
    }
  }
  function currentZones() { return view.frame ? view.frame.weights.zones : []; }

  $('apply-weights').addEventListener('click', () => postWeights({
    alpha_info: Number($('alpha-info').value), alpha_coll: Number($('alpha-coll').value),
    alpha_zone: Number($('alpha-zone').value), alpha_comms: Number($('alpha-comms').value) }));
  $('draw-zone').addEventListener('click', () => {
    view.drawing = [];
    map.classList.add('drawing');
    $('finish-zone').disabled = false;
    message('click the corners of the area on the map', false);
  });
  async function finishZone() {
    if (!view.drawing) return;
    if (view.drawing.length < 3) { message('an area needs at least 3 corners', true); return; }
    const zone = {
      kind: $('zone-kind').value, weight: Number($('zone-weight').value),
      depth_min_m: Number($('zone-dmin').value), depth_max_m: Number($('zone-dmax').value),
      polygon: view.drawing.map((p) => [p[0], p[1]]) };
    view.drawing = null;
    map.classList.remove('drawing');
    $('finish-zone').disabled = true;
    const accepted = await postWeights({ zones: currentZones().concat([zone]) });
    if (accepted && view.frame) view.frame.weights = accepted;
    draw();
  }
  $('finish-zone').addEventListener('click', finishZone);
  map.addEventListener('dblclick', (ev) => { ev.preventDefault(); finishZone(); });
  map.addEventListener('click', (ev) => {
    if (!view.drawing) return;
    const r = map.getBoundingClientRect();
    const x = (ev.clientX - r.left) * map.width / r.width, y = (ev.clientY - r.top) * map.height / r.height;
    const p = view.toWorld(x, y);
    const last = view.drawing[view.drawing.length - 1];
    if (!last || Math.hypot(p[0] - last[0], p[1] - last[1]) > 1e-6) view.drawing.push(p);
    draw();
  });
  $('clear-zones').addEventListener('click', async () => {
    const accepted = await postWeights({ zones: [] });
    if (accepted && view.frame) view.frame.weights = accepted;
    draw();
  });
  for (const el of document.querySelectorAll('input[name=layer]')) el.addEventListener('change', () => refreshLayer(true));
  $('depth').addEventListener('input', () => { updateDepthLabel(); refreshLayer(true); });
  for (const id of ['show-flow', 'show-trails', 'show-plans']) $(id).addEventListener('change', draw);

  // The session's role; with none, the login form until a token is given.
  async function login() {
    const r = await fetch('/api/session');
    const role = r.ok ? (await r.json()).role : 'none';
    if (role !== 'none') return role;
    $('login').hidden = false;
    return new Promise((resolve) => {
      $('login-form').addEventListener('submit', async (ev) => {
        ev.preventDefault();
        const reply = await fetch('/api/login', {
          method: 'POST', headers: { 'Content-Type': 'application/json' },
          body: JSON.stringify({ token: $('login-token').value }) });
        const body = await reply.json();
        if (!reply.ok) { $('login-message').textContent = body.error; return; }
        $('login-token').value = '';
        $('login').hidden = true;
        resolve(body.role);
      });
    });
  }

  async function start() {
    if (!view.role) {
      view.role = await login();
      $('role').textContent = view.role === 'operator' ? 'operator' : 'read-only';
      if (view.role !== 'operator')
        for (const el of document.querySelectorAll('#operator input, #operator button, #operator select')) el.disabled = true;
    }
    try {
      const r = await fetch('/api/config');
      if (!r.ok) throw new Error((await r.json()).error);
      view.config = await r.json();
    } catch (e) {
      $('conn').textContent = 'no field server: ' + (e.message || e);
      setTimeout(start, 2000);
      return;
    }
    $('title').textContent = 'auvmap: ' + view.config.scenario;
    setupGeometry();
    draw();
    const events = new EventSource('/api/events');
    events.onopen = () => { $('conn').textContent = 'live'; };
    events.onerror = () => { $('conn').textContent = 'reconnecting'; };
    events.onmessage = (ev) => onFrame(JSON.parse(ev.data));
  }
  start();
})();
