// Swarm Arena replay viewer. Self-contained: reads the replay embedded in #replay-data and draws
// it on a canvas. No network access, no dependencies.
//
// Test hooks: the URL hash `#step=N` scrubs to step N (through the slider's own input event),
// `&play` starts playback, `&layers=a,b` turns layers on (subgoals, trails, shots, sectors,
// windows, covers, collisions, ids, debug) and `&hide=a,b` off. After every redraw,
// #viewer-state carries data-step, data-index, data-drawn (agents drawn), data-blue and data-red
// (agents drawn per team), data-labels (debug labels drawn) and data-marks (debug marks in the
// frame).
"use strict";
(function () {
  const D = JSON.parse(document.getElementById("replay-data").textContent);
  const P = D.params;
  const FW = D.field[0];
  const FH = D.field[1];
  const TEAM = ["#1f63c6", "#d0312d"];
  const TEAM_FAINT = ["rgba(31,99,198,0.16)", "rgba(208,49,45,0.16)"];
  const TEAM_TRAIL = ["rgba(31,99,198,0.35)", "rgba(208,49,45,0.35)"];
  const SIDE_NAME = ["blue", "red"];
  // Task index = paper code f + 3: search (-3), escape (-2), support (-1), chase (0).
  const TASK_COLOR = ["#8d8d8d", "#f0a500", "#2e9d3a", "#8e24aa"];
  const TASK_LETTER = ["S", "E", "P", "C"];
  const TRAIL = 30;
  const FADE = 4; // frames a shot or elimination stays visible, fading

  if (!D.frames.length) {
    document.getElementById("summary").textContent = "This replay holds no frames: nothing to show.";
    document.getElementById("viewer-state").dataset.drawn = "0";
    return;
  }

  const layers = {};
  for (const box of document.querySelectorAll("input[data-layer]")) {
    layers[box.dataset.layer] = box.checked;
  }

  // ---- precomputation -------------------------------------------------------------------------
  const frames = D.frames;
  const last = frames.length - 1;
  const key = (side, id) => side * 100000 + id;
  const byKey = frames.map((f) => {
    const m = new Map();
    for (const a of f.a) m.set(key(a[0], a[1]), a);
    return m;
  });
  const deadAt = frames.map((f) => {
    const m = new Map();
    for (const d of f.dead || []) m.set(key(d[0], d[1]), d);
    return m;
  });
  const deaths = []; // {side, id, x, y, index}
  frames.forEach((f, i) => {
    for (const d of f.dead || []) deaths.push({ side: d[0], id: d[1], x: d[2], y: d[3], index: i });
  });
  const alive = frames.map((f) => {
    const n = [0, 0];
    for (const a of f.a) n[a[0]] += 1;
    return n;
  });
  const shotsSoFar = [];
  {
    const n = [0, 0];
    for (const f of frames) {
      for (const s of f.shots || []) n[s[0]] += 1;
      shotsSoFar.push([n[0], n[1]]);
    }
  }
  // Position of an agent at frame i, also when it fell during the step that led to i.
  function posAt(i, side, id) {
    const a = byKey[i].get(key(side, id)) || deadAt[i].get(key(side, id));
    if (a) return [a[2], a[3]];
    if (i > 0) {
      const b = byKey[i - 1].get(key(side, id));
      if (b) return [b[2], b[3]];
    }
    return null;
  }

  // ---- DOM ------------------------------------------------------------------------------------
  const $ = (id) => document.getElementById(id);
  const canvas = $("field");
  const ctx = canvas.getContext("2d");
  const tl = $("timeline");
  const tctx = tl.getContext("2d");
  const scrub = $("scrub");
  const playBtn = $("play");
  const speedSel = $("speed");
  const state = $("viewer-state");
  const tooltip = $("tooltip");
  scrub.max = String(last);

  let index = 0;
  let playing = false;
  let hover = null; // agent key under the mouse
  let pinned = null; // agent key clicked
  let k = 1; // px per metre (CSS pixels)
  let dpr = 1;

  const X = (x) => x * k;
  const Y = (y) => (FH - y) * k;

  function resize() {
    dpr = window.devicePixelRatio || 1;
    const w = Math.max(320, canvas.clientWidth || 900);
    k = w / FW;
    const h = FH * k;
    canvas.style.height = h + "px";
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
    const tw = Math.max(320, tl.clientWidth || 900);
    tl.width = Math.round(tw * dpr);
    tl.height = Math.round(56 * dpr);
    draw();
  }

  // ---- field drawing --------------------------------------------------------------------------
  function drawBackground() {
    ctx.fillStyle = "#fbfbf8";
    ctx.fillRect(0, 0, X(FW), Y(0));
    // Spawn zones.
    ctx.fillStyle = "rgba(31,99,198,0.05)";
    ctx.fillRect(X(P.blue_spawn[0]), 0, X(P.blue_spawn[1] - P.blue_spawn[0]), Y(0));
    ctx.fillStyle = "rgba(208,49,45,0.05)";
    ctx.fillRect(X(P.red_spawn[0]), 0, X(P.red_spawn[1] - P.red_spawn[0]), Y(0));
    // 1 m grid, 5 m lines stronger, labels every 5 m.
    ctx.lineWidth = 1;
    for (let x = 0; x <= FW + 1e-6; x += 1) {
      ctx.strokeStyle = x % 5 === 0 ? "#dcdcd6" : "#efefea";
      ctx.beginPath();
      ctx.moveTo(X(x) + 0.5, 0);
      ctx.lineTo(X(x) + 0.5, Y(0));
      ctx.stroke();
    }
    for (let y = 0; y <= FH + 1e-6; y += 1) {
      ctx.strokeStyle = y % 5 === 0 ? "#dcdcd6" : "#efefea";
      ctx.beginPath();
      ctx.moveTo(0, Y(y) + 0.5);
      ctx.lineTo(X(FW), Y(y) + 0.5);
      ctx.stroke();
    }
    ctx.fillStyle = "#a0a09a";
    ctx.font = "10px system-ui, sans-serif";
    ctx.textBaseline = "bottom";
    ctx.textAlign = "left";
    for (let x = 5; x < FW; x += 5) ctx.fillText(x + " m", X(x) + 2, Y(0) - 2);
    ctx.textBaseline = "top";
    for (let y = 5; y < FH; y += 5) ctx.fillText(y + " m", 2, Y(y) + 2);
    // Obstacles.
    ctx.fillStyle = "#77787c";
    ctx.strokeStyle = "#4a4b4f";
    for (const r of D.rects) {
      ctx.fillRect(X(r[0]), Y(r[3]), X(r[2] - r[0]), (r[3] - r[1]) * k);
      ctx.strokeRect(X(r[0]), Y(r[3]), X(r[2] - r[0]), (r[3] - r[1]) * k);
    }
    if (layers.covers) {
      ctx.strokeStyle = "#ff8f00";
      ctx.lineWidth = 1;
      for (const c of D.circles) {
        ctx.beginPath();
        ctx.arc(X(c[0]), Y(c[1]), c[2] * k, 0, 2 * Math.PI);
        ctx.stroke();
      }
    }
  }

  function drawSector(a, strong) {
    const half = P.attack_angle / 2;
    ctx.fillStyle = strong ? TEAM_FAINT[a[0]].replace("0.16", "0.28") : TEAM_FAINT[a[0]];
    ctx.beginPath();
    ctx.moveTo(X(a[2]), Y(a[3]));
    // Canvas angles run clockwise (y down): negate the heading.
    ctx.arc(X(a[2]), Y(a[3]), P.attack_radius * k, -a[4] - half, -a[4] + half);
    ctx.closePath();
    ctx.fill();
  }

  function drawWindow(a) {
    ctx.save();
    ctx.strokeStyle = TEAM[a[0]];
    ctx.globalAlpha = 0.7;
    ctx.setLineDash([4, 3]);
    ctx.lineWidth = 1;
    ctx.strokeRect(
      X(a[2] - P.window_length / 2),
      Y(a[3] + P.window_width / 2),
      P.window_length * k,
      P.window_width * k,
    );
    ctx.restore();
  }

  function drawAgent(a, highlight) {
    const x = X(a[2]);
    const y = Y(a[3]);
    const r = Math.max(P.body_radius * k, 4);
    // Heading tick.
    ctx.strokeStyle = "#222";
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(x, y);
    ctx.lineTo(x + Math.cos(a[4]) * r * 2.3, y - Math.sin(a[4]) * r * 2.3);
    ctx.stroke();
    // Body in team colour, ring in task colour.
    ctx.fillStyle = TEAM[a[0]];
    ctx.beginPath();
    ctx.arc(x, y, r, 0, 2 * Math.PI);
    ctx.fill();
    ctx.strokeStyle = TASK_COLOR[a[6]];
    ctx.lineWidth = Math.max(2, r * 0.35);
    ctx.beginPath();
    ctx.arc(x, y, r + ctx.lineWidth / 2, 0, 2 * Math.PI);
    ctx.stroke();
    if (highlight) {
      ctx.strokeStyle = "#000";
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      ctx.arc(x, y, r * 1.9, 0, 2 * Math.PI);
      ctx.stroke();
    }
    if (r >= 6) {
      ctx.fillStyle = "#fff";
      ctx.font = "bold " + Math.round(r * 1.15) + "px system-ui, sans-serif";
      ctx.textAlign = "center";
      ctx.textBaseline = "middle";
      ctx.fillText(TASK_LETTER[a[6]], x, y + 0.5);
    }
    if (layers.ids) {
      ctx.fillStyle = TEAM[a[0]];
      ctx.font = "11px system-ui, sans-serif";
      ctx.textAlign = "left";
      ctx.textBaseline = "bottom";
      ctx.fillText(String(a[1]), x + r + 2, y - r);
    }
  }

  // A strategy's debug marks (Strategy::debug): dashed lines and small diamonds in a darker team
  // colour, the label in a white box above the agent. Returns the number of labels drawn.
  const MARK = ["#0b3a80", "#8a1510"];
  function drawDebug(f) {
    let labels = 0;
    ctx.save();
    for (const m of f.dbg || []) {
      const color = MARK[m[0]];
      ctx.strokeStyle = color;
      ctx.fillStyle = color;
      ctx.globalAlpha = 0.85;
      ctx.lineWidth = 1.5;
      ctx.setLineDash([6, 3]);
      for (const l of m[4]) {
        ctx.beginPath();
        ctx.moveTo(X(l[0]), Y(l[1]));
        ctx.lineTo(X(l[2]), Y(l[3]));
        ctx.stroke();
      }
      ctx.setLineDash([]);
      for (const p of m[3]) {
        const x = X(p[0]);
        const y = Y(p[1]);
        ctx.beginPath();
        ctx.moveTo(x, y - 4);
        ctx.lineTo(x + 4, y);
        ctx.lineTo(x, y + 4);
        ctx.lineTo(x - 4, y);
        ctx.closePath();
        ctx.fill();
      }
      const at = posAt(index, m[0], m[1]);
      if (m[2] && at) {
        ctx.globalAlpha = 1;
        ctx.font = "11px system-ui, sans-serif";
        ctx.textAlign = "center";
        ctx.textBaseline = "bottom";
        const r = Math.max(P.body_radius * k, 4);
        const w = ctx.measureText(m[2]).width + 6;
        const x = X(at[0]);
        const y = Y(at[1]) - r * 2.4;
        ctx.fillStyle = "rgba(255,255,255,0.85)";
        ctx.fillRect(x - w / 2, y - 14, w, 15);
        ctx.fillStyle = color;
        ctx.fillText(m[2], x, y);
        labels += 1;
      }
    }
    ctx.restore();
    return labels;
  }

  function drawCross(x, y, size, color, width) {
    ctx.strokeStyle = color;
    ctx.lineWidth = width;
    ctx.beginPath();
    ctx.moveTo(x - size, y - size);
    ctx.lineTo(x + size, y + size);
    ctx.moveTo(x + size, y - size);
    ctx.lineTo(x - size, y + size);
    ctx.stroke();
  }

  function drawShots() {
    for (let j = Math.max(1, index - FADE + 1); j <= index; j++) {
      const alpha = 1 - (index - j) / FADE;
      for (const s of frames[j].shots || []) {
        const from = posAt(j, s[0], s[1]);
        const to = posAt(j, 1 - s[0], s[2]);
        if (!from || !to) continue;
        ctx.save();
        ctx.globalAlpha = alpha;
        ctx.strokeStyle = TEAM[s[0]];
        ctx.lineWidth = s[3] ? 3 : 1.5;
        ctx.setLineDash(s[3] ? [] : [5, 4]);
        ctx.beginPath();
        ctx.moveTo(X(from[0]), Y(from[1]));
        ctx.lineTo(X(to[0]), Y(to[1]));
        ctx.stroke();
        // Arrow head at the target.
        const ang = Math.atan2(-(to[1] - from[1]), to[0] - from[0]);
        const hx = X(to[0]);
        const hy = Y(to[1]);
        ctx.setLineDash([]);
        ctx.beginPath();
        ctx.moveTo(hx, hy);
        ctx.lineTo(hx - 9 * Math.cos(ang - 0.4), hy - 9 * Math.sin(ang - 0.4));
        ctx.moveTo(hx, hy);
        ctx.lineTo(hx - 9 * Math.cos(ang + 0.4), hy - 9 * Math.sin(ang + 0.4));
        ctx.stroke();
        ctx.restore();
      }
    }
  }

  function draw() {
    const f = frames[index];
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    drawBackground();
    const focus = pinned !== null ? pinned : hover;

    // Where agents fell so far: faint crosses; fresh eliminations big.
    for (const d of deaths) {
      if (d.index > index) continue;
      const fresh = index - d.index < FADE;
      const x = X(d.x);
      const y = Y(d.y);
      if (fresh) {
        ctx.fillStyle = "rgba(255,200,0,0.45)";
        ctx.beginPath();
        ctx.arc(x, y, Math.max(P.body_radius * k, 4) * 2.2, 0, 2 * Math.PI);
        ctx.fill();
      }
      drawCross(x, y, Math.max(P.body_radius * k, 4) * (fresh ? 1.1 : 0.8), TEAM[d.side], fresh ? 3 : 1.5);
    }
    if (layers.trails) {
      ctx.lineWidth = 1.5;
      for (const a of f.a) {
        ctx.strokeStyle = TEAM_TRAIL[a[0]];
        ctx.beginPath();
        ctx.moveTo(X(a[2]), Y(a[3]));
        for (let j = index - 1; j >= Math.max(0, index - TRAIL); j--) {
          const b = byKey[j].get(key(a[0], a[1]));
          if (!b) break;
          ctx.lineTo(X(b[2]), Y(b[3]));
        }
        ctx.stroke();
      }
    }
    for (const a of f.a) {
      const mine = key(a[0], a[1]) === focus;
      if (layers.sectors || mine) drawSector(a, mine);
      if (layers.windows || mine) drawWindow(a);
    }
    if (layers.subgoals) {
      ctx.save();
      ctx.setLineDash([3, 4]);
      ctx.lineWidth = 1;
      for (const a of f.a) {
        const dx = a[7] - a[2];
        const dy = a[8] - a[3];
        if (dx * dx + dy * dy < 1e-4) continue;
        ctx.strokeStyle = TEAM[a[0]];
        ctx.globalAlpha = 0.55;
        ctx.beginPath();
        ctx.moveTo(X(a[2]), Y(a[3]));
        ctx.lineTo(X(a[7]), Y(a[8]));
        ctx.stroke();
        ctx.setLineDash([]);
        drawCross(X(a[7]), Y(a[8]), 3, TEAM[a[0]], 1.5);
        ctx.setLineDash([3, 4]);
        ctx.lineWidth = 1;
      }
      ctx.restore();
    }
    if (layers.collisions) {
      ctx.strokeStyle = "#ff6d00";
      ctx.lineWidth = 1.5;
      for (const c of f.coll || []) {
        const p = posAt(index, c[0], c[1]);
        if (!p) continue;
        ctx.beginPath();
        ctx.arc(X(p[0]), Y(p[1]), Math.max(P.body_radius * k, 4) * 1.5, 0, 2 * Math.PI);
        ctx.stroke();
      }
    }
    const drawn = [0, 0];
    for (const a of f.a) {
      drawAgent(a, key(a[0], a[1]) === focus);
      drawn[a[0]] += 1;
    }
    if (layers.shots) drawShots();
    const labels = layers.debug ? drawDebug(f) : 0;
    drawTimeline();
    updatePanel(f, drawn, focus);
    state.dataset.labels = String(labels);
    state.dataset.marks = String((f.dbg || []).length);
  }

  // ---- timeline strip: alive agents per team over the match, eliminations, cursor -------------
  function drawTimeline() {
    const w = tl.width / dpr;
    const h = tl.height / dpr;
    tctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    tctx.clearRect(0, 0, w, h);
    tctx.fillStyle = "#f4f4f1";
    tctx.fillRect(0, 0, w, h);
    const n = Math.max(1, D.scale);
    const tx = (i) => (last > 0 ? (i / last) * (w - 2) + 1 : 1);
    const ty = (v) => h - 6 - (v / n) * (h - 14);
    for (const side of [0, 1]) {
      // Red one pixel lower, so equal counts show both lines.
      const off = side === 0 ? -1 : 1;
      tctx.strokeStyle = TEAM[side];
      tctx.lineWidth = 2;
      tctx.beginPath();
      tctx.moveTo(tx(0), ty(alive[0][side]) + off);
      for (let i = 1; i <= last; i++) {
        tctx.lineTo(tx(i), ty(alive[i - 1][side]) + off);
        tctx.lineTo(tx(i), ty(alive[i][side]) + off);
      }
      tctx.stroke();
    }
    for (const d of deaths) {
      tctx.fillStyle = TEAM[d.side];
      tctx.fillRect(tx(d.index) - 1, 0, 2, 5);
    }
    tctx.fillStyle = "#000";
    tctx.fillRect(tx(index) - 1, 0, 2, h);
    tctx.fillStyle = "#6b6b70";
    tctx.font = "10px system-ui, sans-serif";
    tctx.textBaseline = "top";
    tctx.textAlign = "right";
    tctx.fillText("alive per team", w - 4, 6);
  }

  // ---- side panel -----------------------------------------------------------------------------
  function fmt(v, d) {
    return Number(v).toFixed(d);
  }

  function agentText(a) {
    const mark = (frames[index].dbg || []).find((m) => m[0] === a[0] && m[1] === a[1]);
    return (
      (mark && mark[2] ? "debug: " + mark[2] + "\n" : "") +
      SIDE_NAME[a[0]] + " #" + a[1] + "\n" +
      "pos (" + fmt(a[2], 2) + ", " + fmt(a[3], 2) + ") m\n" +
      "heading " + fmt((a[4] * 180) / Math.PI, 1) + "\u00b0, speed " + fmt(a[5], 2) + " m/s\n" +
      "task " + D.tasks[a[6]] + "\n" +
      "subgoal (" + fmt(a[7], 2) + ", " + fmt(a[8], 2) + ") m"
    );
  }

  function updatePanel(f, drawn, focus) {
    const t = f.s * P.dt;
    $("clock").textContent = "step " + f.s + " of " + P.max_steps + " \u00b7 t = " + fmt(t, 1) + " s";
    $("counter").textContent = "step " + f.s + " / " + frames[last].s;
    for (const side of [0, 1]) {
      $(SIDE_NAME[side] + "-alive").textContent = alive[index][side] + " / " + D.scale;
      $(SIDE_NAME[side] + "-shots").textContent = String(shotsSoFar[index][side]);
    }
    scrub.value = String(index);
    const fa = focus !== null ? byKey[index].get(focus) : null;
    $("agent-box").hidden = !fa;
    if (fa) $("agent-info").textContent = agentText(fa);
    state.dataset.step = String(f.s);
    state.dataset.index = String(index);
    state.dataset.drawn = String(drawn[0] + drawn[1]);
    state.dataset.blue = String(drawn[0]);
    state.dataset.red = String(drawn[1]);
    state.textContent = "step " + f.s + ": " + drawn[0] + " blue, " + drawn[1] + " red drawn";
  }

  function legendIcon(paint) {
    const c = document.createElement("canvas");
    c.width = 28 * dpr;
    c.height = 16 * dpr;
    c.style.width = "28px";
    c.style.height = "16px";
    const g = c.getContext("2d");
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    paint(g);
    return c;
  }

  function buildLegend() {
    const ul = $("legend");
    const item = (paint, text) => {
      const li = document.createElement("li");
      li.appendChild(legendIcon(paint));
      li.appendChild(document.createTextNode(text));
      ul.appendChild(li);
    };
    const disc = (fill, ring) => (g) => {
      g.fillStyle = fill;
      g.beginPath();
      g.arc(14, 8, 5, 0, 2 * Math.PI);
      g.fill();
      if (ring) {
        g.strokeStyle = ring;
        g.lineWidth = 2.5;
        g.beginPath();
        g.arc(14, 8, 6.2, 0, 2 * Math.PI);
        g.stroke();
      }
    };
    item(disc(TEAM[0]), "blue agent (" + D.blue.name + ")");
    item(disc(TEAM[1]), "red agent (" + D.red.name + ")");
    D.tasks.forEach((name, i) => {
      item(disc("#bbb", TASK_COLOR[i]), "ring / letter " + TASK_LETTER[i] + ": task " + name);
    });
    item((g) => {
      g.strokeStyle = "#222";
      g.lineWidth = 2;
      g.beginPath();
      g.moveTo(8, 8);
      g.lineTo(24, 8);
      g.stroke();
    }, "heading");
    item((g) => {
      g.setLineDash([3, 3]);
      g.strokeStyle = TEAM[0];
      g.beginPath();
      g.moveTo(2, 8);
      g.lineTo(22, 8);
      g.stroke();
      g.setLineDash([]);
      g.lineWidth = 1.5;
      g.beginPath();
      g.moveTo(20, 5);
      g.lineTo(26, 11);
      g.moveTo(26, 5);
      g.lineTo(20, 11);
      g.stroke();
    }, "subgoal line and subgoal");
    item((g) => {
      g.strokeStyle = TEAM[0];
      g.lineWidth = 3;
      g.beginPath();
      g.moveTo(2, 8);
      g.lineTo(26, 8);
      g.stroke();
    }, "shot that hit");
    item((g) => {
      g.strokeStyle = TEAM[0];
      g.lineWidth = 1.5;
      g.setLineDash([5, 4]);
      g.beginPath();
      g.moveTo(2, 8);
      g.lineTo(26, 8);
      g.stroke();
    }, "shot that missed");
    item((g) => {
      g.strokeStyle = TEAM[1];
      g.lineWidth = 2;
      g.beginPath();
      g.moveTo(9, 3);
      g.lineTo(19, 13);
      g.moveTo(19, 3);
      g.lineTo(9, 13);
      g.stroke();
    }, "eliminated (where it fell)");
    item((g) => {
      g.fillStyle = TEAM_FAINT[0].replace("0.16", "0.35");
      g.beginPath();
      g.moveTo(4, 12);
      g.arc(4, 12, 20, -0.75, 0.0);
      g.closePath();
      g.fill();
    }, "attack sector (radius " + P.attack_radius + " m)");
    item((g) => {
      g.strokeStyle = TEAM[0];
      g.setLineDash([4, 3]);
      g.strokeRect(6, 2, 16, 12);
    }, "observation window (" + P.window_length + " \u00d7 " + P.window_width + " m)");
    item((g) => {
      g.fillStyle = "#77787c";
      g.fillRect(4, 3, 20, 10);
    }, "obstacle");
    item((g) => {
      g.strokeStyle = "#ff8f00";
      g.beginPath();
      g.arc(14, 8, 5, 0, 2 * Math.PI);
      g.stroke();
    }, "covering circle (radius " + P.cover_radius + " m)");
    item((g) => {
      g.strokeStyle = MARK[0];
      g.fillStyle = MARK[0];
      g.lineWidth = 1.5;
      g.setLineDash([6, 3]);
      g.beginPath();
      g.moveTo(2, 8);
      g.lineTo(20, 8);
      g.stroke();
      g.beginPath();
      g.moveTo(23, 4);
      g.lineTo(27, 8);
      g.lineTo(23, 12);
      g.lineTo(19, 8);
      g.closePath();
      g.fill();
    }, "debug marks: a strategy's own lines, points and labels");
  }

  function summary() {
    let s = "V" + D.scale + " \u00b7 seed " + D.seed + " \u00b7 blue " + D.blue.name + " " + D.blue.version +
      " vs red " + D.red.name + " " + D.red.version;
    if (D.end) {
      const w = D.end.winner === "draw" ? "draw" : D.end.winner + " wins";
      s += " \u00b7 " + w + " (" + String(D.end.reason).replace(/_/g, " ") + ") after " + D.end.steps + " steps";
      if (D.end.faults && D.end.faults.length) {
        s += " \u00b7 fault: " + D.end.faults.map((f) => f.side + " " + f.kind + " at step " + f.step + ": " + f.message).join("; ");
      }
    } else {
      s += " \u00b7 replay cut short (no end record)";
    }
    $("summary").textContent = s;
    $("blue-name").textContent = D.blue.name;
    $("red-name").textContent = D.red.name;
  }

  // ---- interaction ----------------------------------------------------------------------------
  function seek(i) {
    index = Math.max(0, Math.min(last, i | 0));
    draw();
  }
  scrub.addEventListener("input", () => {
    setPlaying(false);
    seek(Number(scrub.value));
  });
  $("prev").addEventListener("click", () => {
    setPlaying(false);
    seek(index - 1);
  });
  $("next").addEventListener("click", () => {
    setPlaying(false);
    seek(index + 1);
  });
  for (const box of document.querySelectorAll("input[data-layer]")) {
    box.addEventListener("change", () => {
      layers[box.dataset.layer] = box.checked;
      draw();
    });
  }

  let lastTime = null;
  let acc = 0;
  function tick(now) {
    if (!playing) return;
    if (lastTime !== null) {
      const stepsPerSecond = Number(speedSel.value) / P.dt;
      acc += ((now - lastTime) / 1000) * stepsPerSecond;
      const n = Math.floor(acc);
      if (n > 0) {
        acc -= n;
        index = Math.min(last, index + n);
        draw();
        if (index >= last) {
          setPlaying(false);
          return;
        }
      }
    }
    lastTime = now;
    requestAnimationFrame(tick);
  }
  function setPlaying(on) {
    if (on === playing) return;
    playing = on;
    playBtn.innerHTML = on ? "&#10074;&#10074; pause" : "&#9654; play";
    if (on) {
      if (index >= last) seek(0);
      lastTime = null;
      acc = 0;
      requestAnimationFrame(tick);
    }
  }
  playBtn.addEventListener("click", () => setPlaying(!playing));
  document.addEventListener("keydown", (e) => {
    if (e.target && e.target.tagName === "SELECT") return;
    if (e.key === " ") {
      e.preventDefault();
      setPlaying(!playing);
    } else if (e.key === "ArrowLeft") {
      setPlaying(false);
      seek(index - 1);
    } else if (e.key === "ArrowRight") {
      setPlaying(false);
      seek(index + 1);
    }
  });

  function agentNear(ev) {
    const rect = canvas.getBoundingClientRect();
    const mx = (ev.clientX - rect.left) / k;
    const my = FH - (ev.clientY - rect.top) / k;
    let best = null;
    let bestD = Math.max(2 * P.body_radius, 8 / k) ** 2;
    for (const a of frames[index].a) {
      const d = (a[2] - mx) ** 2 + (a[3] - my) ** 2;
      if (d <= bestD) {
        bestD = d;
        best = a;
      }
    }
    return { best, px: ev.clientX - rect.left, py: ev.clientY - rect.top };
  }
  canvas.addEventListener("mousemove", (ev) => {
    const { best, px, py } = agentNear(ev);
    const h = best ? key(best[0], best[1]) : null;
    if (best) {
      tooltip.hidden = false;
      tooltip.textContent = agentText(best);
      tooltip.style.left = Math.min(px + 14, canvas.clientWidth - 190) + "px";
      tooltip.style.top = py + 14 + "px";
    } else {
      tooltip.hidden = true;
    }
    if (h !== hover) {
      hover = h;
      if (!playing) draw();
    }
  });
  canvas.addEventListener("mouseleave", () => {
    tooltip.hidden = true;
    hover = null;
    if (!playing) draw();
  });
  canvas.addEventListener("click", (ev) => {
    const { best } = agentNear(ev);
    const h = best ? key(best[0], best[1]) : null;
    pinned = h === pinned ? null : h;
    draw();
  });
  tl.addEventListener("click", (ev) => {
    const rect = tl.getBoundingClientRect();
    setPlaying(false);
    seek(Math.round(((ev.clientX - rect.left) / rect.width) * last));
  });

  // `#step=N&play&layers=a,b`: scrub through the slider's own input path, as a user would.
  function applyHash() {
    const h = new URLSearchParams(location.hash.replace(/^#/, ""));
    for (const [param, on] of [["layers", true], ["hide", false]]) {
      if (!h.has(param)) continue;
      for (const name of h.get(param).split(",")) {
        const box = document.querySelector('input[data-layer="' + name + '"]');
        if (box) {
          box.checked = on;
          layers[name] = on;
        }
      }
    }
    if (h.has("step")) {
      const want = Number(h.get("step"));
      let i = frames.findIndex((f) => f.s >= want);
      if (i < 0) i = last;
      scrub.value = String(i);
      scrub.dispatchEvent(new Event("input"));
    } else {
      draw();
    }
    if (h.has("play")) setPlaying(true);
  }
  window.addEventListener("hashchange", applyHash);
  window.addEventListener("resize", resize);

  summary();
  buildLegend();
  resize();
  applyHash();
})();
