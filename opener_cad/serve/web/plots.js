// The live page's two plots, drawn from the server's data: the feasible-region map (the grid of
// opener-cad map through the design) and the furrow profile w(z) sliced from the meshes.

const PAD = { left: 56, right: 12, top: 12, bottom: 40 };

function niceTicks(lo, hi, count) {
  const raw = (hi - lo) / count;
  const power = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * power).find((s) => s >= raw);
  const ticks = [];
  for (let t = Math.ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) ticks.push(Number(t.toPrecision(10)));
  return ticks;
}

function axes(ctx, w, h, xr, yr, xLabel, yLabel) {
  const sx = (x) => PAD.left + (x - xr[0]) / (xr[1] - xr[0]) * (w - PAD.left - PAD.right);
  const sy = (y) => h - PAD.bottom - (y - yr[0]) / (yr[1] - yr[0]) * (h - PAD.top - PAD.bottom);
  ctx.strokeStyle = "#37474f";
  ctx.fillStyle = "#37474f";
  ctx.lineWidth = 1;
  ctx.font = "11px sans-serif";
  ctx.strokeRect(PAD.left, PAD.top, w - PAD.left - PAD.right, h - PAD.top - PAD.bottom);
  ctx.textAlign = "center";
  for (const t of niceTicks(xr[0], xr[1], 6)) {
    ctx.beginPath(); ctx.moveTo(sx(t), h - PAD.bottom); ctx.lineTo(sx(t), h - PAD.bottom + 4); ctx.stroke();
    ctx.fillText(String(t), sx(t), h - PAD.bottom + 15);
  }
  ctx.fillText(xLabel, (PAD.left + w - PAD.right) / 2, h - 6);
  ctx.textAlign = "right";
  for (const t of niceTicks(yr[0], yr[1], 6)) {
    ctx.beginPath(); ctx.moveTo(PAD.left - 4, sy(t)); ctx.lineTo(PAD.left, sy(t)); ctx.stroke();
    ctx.fillText(String(t), PAD.left - 6, sy(t) + 4);
  }
  ctx.save();
  ctx.translate(12, (PAD.top + h - PAD.bottom) / 2);
  ctx.rotate(-Math.PI / 2);
  ctx.textAlign = "center";
  ctx.fillText(yLabel, 0, 0);
  ctx.restore();
  return { sx, sy };
}

function bytes(b64) {
  const text = atob(b64);
  const out = new Uint8Array(text.length);
  for (let i = 0; i < text.length; i++) out[i] = text.charCodeAt(i);
  return out;
}

// The map: clearance in colour (the colour table of opener-cad map), the points where the boundary rule
// fails darkened, undetermined ones grey, the boundary in white, the paper's box, Table 3's runs, the
// paper's optimum (a star) and the design (red).
export function drawMap(canvas, m, colours, point) {
  const ctx = canvas.getContext("2d");
  const w = canvas.width, h = canvas.height;
  ctx.clearRect(0, 0, w, h);
  const n = m.resolution;
  const xs = m.x.values, ys = m.y.values;
  const dx = (xs[1] - xs[0]) / 2, dy = (ys[1] - ys[0]) / 2;
  const xr = [xs[0] - dx, xs[n - 1] + dx], yr = [ys[0] - dy, ys[n - 1] + dy];
  const values = bytes(m.clearance.bytes), feasible = bytes(m.feasible);
  const image = new ImageData(n, n);
  for (let j = 0; j < n; j++) {
    for (let i = 0; i < n; i++) {
      const k = j * n + i, o = ((n - 1 - j) * n + i) * 4;
      const v = values[k];
      let [r, g, b] = v === 255 ? [200, 200, 200] : colours[Math.round(v * 255 / 254)];
      if (feasible[k] === 1) { r *= 0.45; g *= 0.45; b *= 0.45; }
      if (feasible[k] === 0) { r = 150; g = 150; b = 150; }
      image.data[o] = r; image.data[o + 1] = g; image.data[o + 2] = b; image.data[o + 3] = 255;
    }
  }
  const tile = document.createElement("canvas");
  tile.width = n; tile.height = n;
  tile.getContext("2d").putImageData(image, 0, 0);
  const { sx, sy } = axes(ctx, w, h, xr, yr, `${m.x.key} [${m.x.unit}]`, `${m.y.key} [${m.y.unit}]`);
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(tile, sx(xr[0]), sy(yr[1]), sx(xr[1]) - sx(xr[0]), sy(yr[0]) - sy(yr[1]));
  ctx.save();
  ctx.beginPath();
  ctx.rect(sx(xr[0]), sy(yr[1]), sx(xr[1]) - sx(xr[0]), sy(yr[0]) - sy(yr[1]));
  ctx.clip();
  ctx.strokeStyle = "#ffffff";
  ctx.lineWidth = 2;
  for (const line of m.boundary) {
    ctx.beginPath();
    line.forEach(([x, y], i) => (i ? ctx.lineTo(sx(x), sy(y)) : ctx.moveTo(sx(x), sy(y))));
    ctx.stroke();
  }
  if (m.paper_box) {
    const [[x0, x1], [y0, y1]] = m.paper_box;
    ctx.strokeStyle = "#000000";
    ctx.lineWidth = 1;
    ctx.strokeRect(sx(x0), sy(y1), sx(x1) - sx(x0), sy(y0) - sy(y1));
  }
  ctx.strokeStyle = "#000000";
  for (const [x, y] of m.table3 || []) { ctx.beginPath(); ctx.arc(sx(x), sy(y), 4, 0, 2 * Math.PI); ctx.stroke(); }
  if (m.optimum) star(ctx, sx(m.optimum[0]), sy(m.optimum[1]));
  ctx.restore();
  const px = Math.min(Math.max(sx(point[0]), PAD.left), w - PAD.right);
  const py = Math.min(Math.max(sy(point[1]), PAD.top), h - PAD.bottom);
  ctx.fillStyle = "#d50000";
  ctx.strokeStyle = "#ffffff";
  ctx.lineWidth = 2;
  ctx.beginPath(); ctx.arc(px, py, 6, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
}

function star(ctx, x, y) {
  ctx.beginPath();
  for (let i = 0; i < 10; i++) {
    const r = i % 2 ? 4 : 10, a = -Math.PI / 2 + i * Math.PI / 5;
    ctx.lineTo(x + r * Math.cos(a), y + r * Math.sin(a));
  }
  ctx.closePath();
  ctx.fillStyle = "#ffd700";
  ctx.fill();
  ctx.strokeStyle = "#000000";
  ctx.lineWidth = 1;
  ctx.stroke();
}

// The furrow's cross-section: w(z) from the mesh slices, drawn symmetric about y = 0, and eq. 20's b at
// the bottom.
export function drawFurrow(canvas, f) {
  const ctx = canvas.getContext("2d");
  const w = canvas.width, h = canvas.height;
  ctx.clearRect(0, 0, w, h);
  const profile = f.profile_mm;
  const half = Math.max(...profile.map(([, width]) => width)) / 2 * 1.1 || 1;
  const zr = [profile[0][0] - 2, 2];
  const { sx, sy } = axes(ctx, w, h, [-half, half], zr, "y [mm]", "z [mm]");
  ctx.fillStyle = "rgba(141, 110, 99, 0.45)";
  ctx.strokeStyle = "#4e342e";
  ctx.beginPath();
  profile.forEach(([z, width], i) => (i ? ctx.lineTo(sx(width / 2), sy(z)) : ctx.moveTo(sx(width / 2), sy(z))));
  for (let i = profile.length - 1; i >= 0; i--) ctx.lineTo(sx(-profile[i][1] / 2), sy(profile[i][0]));
  ctx.closePath();
  ctx.fill();
  ctx.stroke();
  const b = f.eq20_width_mm / 2, z0 = profile[0][0];
  ctx.strokeStyle = "#1565c0";
  ctx.lineWidth = 2;
  ctx.beginPath(); ctx.moveTo(sx(-b), sy(z0)); ctx.lineTo(sx(b), sy(z0)); ctx.stroke();
  ctx.fillStyle = "#1565c0";
  ctx.textAlign = "center";
  ctx.fillText(`b = ${f.eq20_width_mm.toFixed(2)} mm (eq. 20)`, sx(0), sy(z0) - 6);
}
