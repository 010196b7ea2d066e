// armdyn's viewer page: draws the scene and the plots the page's data (JSON in #armdyn-data,
// written by crates/armdyn-view) describes, with three.js (the global THREE). The poses of the
// bodies are the library's forward kinematics, computed before the page was written; this script
// only places the bodies, draws, plays and plots. window.armdyn is its interface for tests.
(function () {
  'use strict';

  const api = (window.armdyn = { ready: false, errors: [] });

  function report(message) {
    api.errors.push(String(message));
    const box = document.getElementById('message');
    if (box) {
      box.hidden = false;
      box.textContent = String(message);
    }
  }
  window.addEventListener('error', (e) => report(e.message));

  // ---- data -------------------------------------------------------------------------------
  const data = JSON.parse(document.getElementById('armdyn-data').textContent);
  const littleEndian = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

  function bytes(b64) {
    const s = atob(b64);
    const out = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
    return out.buffer;
  }
  function typed(b64, Type, size, getter) {
    const buffer = bytes(b64);
    if (littleEndian) return new Type(buffer);
    const view = new DataView(buffer);
    const out = new Type(buffer.byteLength / size);
    for (let i = 0; i < out.length; i++) out[i] = view[getter](i * size, true);
    return out;
  }
  const f32 = (b) => typed(b, Float32Array, 4, 'getFloat32');
  const f64 = (b) => typed(b, Float64Array, 8, 'getFloat64');
  const u32 = (b) => typed(b, Uint32Array, 4, 'getUint32');

  const nv = data.joints.length;
  const frameCount = data.frames.count;
  const times = f64(data.frames.t);
  const bodyPoses = f32(data.frames.bodies);
  const tipPath = f32(data.frames.tip);
  const view = data.view;
  const size = view.size;
  const animated = frameCount > 1;
  if (!animated) document.body.classList.add('pose');

  // ---- header, notes ----------------------------------------------------------------------
  const ee = data.scene.end_effector;
  const span = animated
    ? `${frameCount} of ${data.frames.samples} samples shown, t = 0 … ${fmt(times[frameCount - 1])} s`
    : 'one configuration';
  document.getElementById('info').textContent =
    `${data.model} · ${nv} joint${nv === 1 ? '' : 's'} · ${span} · end effector: ${ee.frame} · ${data.generator}`;
  const notes = document.getElementById('notes');
  for (const n of data.scene.notes) {
    const li = document.createElement('li');
    li.textContent = n;
    notes.appendChild(li);
  }

  function fmt(x) {
    const a = Math.abs(x);
    if (a !== 0 && (a < 1e-3 || a >= 1e5)) return x.toExponential(2);
    return String(Math.round(x * 1000) / 1000);
  }

  // ---- three.js scene ---------------------------------------------------------------------
  const up = new THREE.Vector3(...view.up);
  THREE.Object3D.DEFAULT_UP.copy(up);
  const box = document.getElementById('canvas-box');
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true });
  } catch (e) {
    report('WebGL is not available in this browser, so the arm cannot be drawn (the plots still work): ' + e.message);
  }
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf3f4f6);
  const camera = new THREE.PerspectiveCamera(38, 1, size * 0.005, size * 200);
  camera.up.copy(up);
  camera.position.set(...view.camera);
  let controls = null;
  if (renderer) {
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    box.appendChild(renderer.domElement);
    controls = new THREE.OrbitControls(camera, renderer.domElement);
    controls.target.set(...view.target);
    controls.update();
    controls.addEventListener('change', () => requestRender());
  }

  const hemi = new THREE.HemisphereLight(0xffffff, 0x8a8f99, 2.2);
  hemi.position.copy(up);
  scene.add(hemi);
  const sun = new THREE.DirectionalLight(0xffffff, 2.0);
  sun.position.set(...view.camera).add(up.clone().multiplyScalar(size * 2));
  sun.target.position.set(...view.target);
  scene.add(sun, sun.target);

  // floor grid through view.floor, perpendicular to up, on a 1-2-5 spacing
  {
    const width = 2 * view.floor_half_width;
    const raw = width / 16;
    const decade = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * decade).find((s) => s >= raw);
    const divisions = 2 * Math.ceil(width / step / 2);
    const grid = new THREE.GridHelper(divisions * step, divisions, 0x9aa0aa, 0xd5d8dd);
    grid.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), up);
    grid.position.set(...view.floor);
    grid.name = 'floor';
    scene.add(grid);
  }

  const radius = Math.max(0.02 * size, 1e-3);
  const colours = {
    skeleton: 0x1f4e8c,
    base: 0x444a55,
    revolute: 0xff7f0e,
    prismatic: 0x2ca02c,
    com: 0x3c3c3c,
    tip: 0xd62728,
    trace: 0xff7f0e,
    shape: 0xb9bec7,
  };
  const matte = (colour, opacity) =>
    new THREE.MeshStandardMaterial({
      color: colour,
      roughness: 0.55,
      metalness: 0.1,
      transparent: opacity < 1,
      opacity,
    });

  const layerNames = ['visual', 'skeleton', 'axes', 'com', 'frames', 'trace'];
  const layerLabels = {
    visual: 'visual geometry',
    skeleton: 'skeleton',
    axes: 'joint axes',
    com: 'centres of mass',
    frames: 'frames',
    trace: 'end-effector path',
  };
  const layers = {}; // name -> array of objects
  for (const n of layerNames) layers[n] = [];

  const meshGeometries = data.scene.meshes.map((m) => {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(f32(m.positions), 3));
    g.setIndex(new THREE.BufferAttribute(u32(m.indices), 1));
    g.computeBoundingSphere();
    return g;
  });

  const along = (a, b) => {
    const d = new THREE.Vector3().subVectors(b, a);
    const q = new THREE.Quaternion().setFromUnitVectors(new THREE.Vector3(0, 1, 0), d.clone().normalize());
    return { length: d.length(), q, mid: new THREE.Vector3().addVectors(a, b).multiplyScalar(0.5) };
  };
  const ySegment = (geometry, material, a, b) => {
    const s = along(a, b);
    const m = new THREE.Mesh(geometry, material);
    m.quaternion.copy(s.q);
    m.position.copy(s.mid);
    return m;
  };

  const maxMass = Math.max(0, ...data.scene.bodies.map((b) => b.mass));
  const hasShapes = [data.scene.base, ...data.scene.bodies].some((b) => b.shapes.length > 0);

  function shapeObject(s) {
    const colour = s.color ? new THREE.Color(s.color[0], s.color[1], s.color[2]) : new THREE.Color(colours.shape);
    const material = matte(colour, s.color ? s.color[3] : 1);
    material.side = THREE.DoubleSide;
    let geometry;
    if (s.kind === 'box') geometry = new THREE.BoxGeometry(s.size[0], s.size[1], s.size[2]);
    else if (s.kind === 'sphere') geometry = new THREE.SphereGeometry(s.size[0], 32, 16);
    else if (s.kind === 'cylinder') geometry = new THREE.CylinderGeometry(s.size[0], s.size[0], s.size[1], 32);
    else if (s.kind === 'capsule') geometry = new THREE.CapsuleGeometry(s.size[0], s.size[1], 8, 24);
    else if (s.kind === 'mesh') {
      geometry = meshGeometries[s.mesh];
      material.flatShading = true;
    } else return null;
    const m = new THREE.Mesh(geometry, material);
    if (s.kind === 'cylinder' || s.kind === 'capsule') {
      // three.js builds them along y; URDF's axis is z
      const inner = m;
      inner.rotation.x = Math.PI / 2;
      const outer = new THREE.Group();
      outer.add(inner);
      placeShape(outer, s);
      return outer;
    }
    placeShape(m, s);
    if (s.kind === 'mesh') m.scale.set(s.size[0], s.size[1], s.size[2]);
    return m;
  }
  function placeShape(object, s) {
    object.position.set(...s.pose.p);
    object.quaternion.set(...s.pose.q);
    object.name = `${s.kind} of ${s.link}`;
  }

  function buildBody(b, isBase) {
    const group = new THREE.Group();
    group.name = b.name;
    group.userData.body = !isBase;
    const part = (layer) => {
      const g = new THREE.Group();
      g.name = layer;
      group.add(g);
      layers[layer].push({ object: g, body: b, isBase });
      return g;
    };
    const skeleton = part('skeleton');
    const capsuleMaterial = matte(isBase ? colours.base : colours.skeleton, 1);
    for (const [a, e] of b.segments) {
      const pa = new THREE.Vector3(...a);
      const pe = new THREE.Vector3(...e);
      const length = pa.distanceTo(pe);
      skeleton.add(ySegment(new THREE.CapsuleGeometry(radius, length, 6, 16), capsuleMaterial, pa, pe));
    }
    if (!isBase) {
      const joint = new THREE.Mesh(new THREE.SphereGeometry(radius * 1.35, 24, 12), matte(0xffffff, 1));
      joint.name = 'joint';
      skeleton.add(joint);
      const axes = part('axes');
      const axis = new THREE.Vector3(...b.axis);
      const half = axis.clone().multiplyScalar(radius * 2.6);
      if (b.kind === 'prismatic') {
        const rod = ySegment(
          new THREE.CylinderGeometry(radius * 0.45, radius * 0.45, 1, 12),
          matte(colours.prismatic, 1),
          half.clone().negate().multiplyScalar(1.6),
          half.clone().multiplyScalar(1.6),
        );
        rod.scale.y = half.length() * 3.2;
        axes.add(rod);
        const cone = ySegment(new THREE.ConeGeometry(radius, radius * 2, 16), matte(colours.prismatic, 1), half.clone().multiplyScalar(1.6), half.clone().multiplyScalar(2.4));
        axes.add(cone);
      } else {
        axes.add(
          ySegment(new THREE.CylinderGeometry(radius * 0.8, radius * 0.8, 1, 24), matte(colours.revolute, 1), half.clone().negate(), half),
        );
        axes.children[axes.children.length - 1].scale.y = 2 * half.length();
      }
      if (b.mass > 0 && maxMass > 0) {
        const com = part('com');
        const r = 2.0 * radius * Math.cbrt(b.mass / maxMass);
        const sphere = new THREE.Mesh(new THREE.SphereGeometry(r, 24, 12), matte(colours.com, 0.6));
        sphere.position.set(...b.com);
        sphere.name = `centre of mass of ${b.name} (${fmt(b.mass)} kg)`;
        com.add(sphere);
      }
    }
    const visual = part('visual');
    for (const s of b.shapes) {
      const o = shapeObject(s);
      if (o) visual.add(o);
    }
    return group;
  }

  const base = buildBody(data.scene.base, true);
  scene.add(base);
  const bodies = data.scene.bodies.map((b) => {
    const g = buildBody(b, false);
    scene.add(g);
    return g;
  });

  // named frames, on demand
  for (const f of data.scene.frames) {
    const h = new THREE.AxesHelper(0.08 * size);
    h.position.set(...f.pose.p);
    h.quaternion.set(...f.pose.q);
    h.name = `frame ${f.name}`;
    const g = new THREE.Group();
    g.add(h);
    (f.body === null ? base : bodies[f.body]).add(g);
    layers.frames.push({ object: g, body: null, isBase: f.body === null });
  }

  // the end effector and its path
  const tip = new THREE.Mesh(new THREE.SphereGeometry(radius * 1.2, 24, 12), matte(colours.tip, 1));
  tip.name = `end effector ${ee.frame}`;
  tip.position.set(...ee.offset);
  bodies[ee.body].add(tip);
  const pathPoints = new THREE.BufferAttribute(tipPath, 3);
  const pathOf = () => new THREE.BufferGeometry().setAttribute('position', pathPoints);
  const fullPath = new THREE.Line(pathOf(), new THREE.LineBasicMaterial({ color: colours.trace, transparent: true, opacity: 0.35 }));
  const pastPath = new THREE.Line(pathOf(), new THREE.LineBasicMaterial({ color: colours.trace }));
  const trace = new THREE.Group();
  trace.add(fullPath, pastPath);
  trace.name = 'end-effector path';
  if (animated) scene.add(trace);
  layers.trace.push({ object: trace, body: null, isBase: true });

  // ---- layers -----------------------------------------------------------------------------
  const shown = {
    visual: true,
    skeleton: !hasShapes,
    axes: true,
    com: true,
    frames: false,
    trace: true,
  };
  function applyLayers() {
    for (const n of layerNames) {
      for (const { object, body } of layers[n]) {
        // a body without shapes keeps its skeleton: it would not be drawn at all otherwise
        const always = n === 'skeleton' && body && body.shapes.length === 0;
        object.visible = shown[n] || always;
      }
    }
    requestRender();
  }
  const fieldset = document.getElementById('layers');
  for (const n of layerNames) {
    if (n === 'visual' && !hasShapes) continue;
    if (n === 'trace' && !animated) continue;
    const label = document.createElement('label');
    const check = document.createElement('input');
    check.type = 'checkbox';
    check.checked = shown[n];
    check.id = `layer-${n}`;
    check.addEventListener('change', () => {
      shown[n] = check.checked;
      applyLayers();
    });
    label.append(check, ' ' + layerLabels[n]);
    fieldset.appendChild(label);
  }

  // ---- time -------------------------------------------------------------------------------
  const slider = document.getElementById('time');
  const clock = document.getElementById('clock');
  const playButton = document.getElementById('play');
  const speedSelect = document.getElementById('speed');
  slider.max = String(frameCount - 1);
  let current = 0;
  let playing = false;
  let clockTime = 0;
  let lastWall = 0;

  function setFrame(k) {
    k = Math.max(0, Math.min(frameCount - 1, Math.round(k)));
    current = k;
    for (let i = 0; i < nv; i++) {
      const o = (k * nv + i) * 7;
      bodies[i].position.set(bodyPoses[o], bodyPoses[o + 1], bodyPoses[o + 2]);
      bodies[i].quaternion.set(bodyPoses[o + 3], bodyPoses[o + 4], bodyPoses[o + 5], bodyPoses[o + 6]);
    }
    pastPath.geometry.setDrawRange(0, k + 1);
    if (String(k) !== slider.value) slider.value = String(k);
    clock.textContent = `t = ${times[k].toFixed(3)} s / ${fmt(times[frameCount - 1])} s`;
    drawCursors();
    requestRender();
  }
  // the last sample at or before t
  function frameAt(t) {
    let lo = 0;
    let hi = frameCount - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (times[mid] <= t) lo = mid;
      else hi = mid - 1;
    }
    return lo;
  }
  // the sample nearest to t
  function nearestFrame(t) {
    const k = frameAt(t);
    if (k + 1 < frameCount && Math.abs(times[k + 1] - t) < Math.abs(times[k] - t)) return k + 1;
    return k;
  }
  function setPlaying(on) {
    playing = on && animated;
    playButton.innerHTML = playing ? '&#10074;&#10074;' : '&#9654;';
    if (playing) {
      if (current >= frameCount - 1) setFrame(0);
      clockTime = times[current];
      lastWall = performance.now();
      requestAnimationFrame(tick);
    }
  }
  function tick(now) {
    if (!playing) return;
    clockTime += ((now - lastWall) / 1000) * Number(speedSelect.value);
    lastWall = now;
    const end = times[frameCount - 1];
    if (clockTime >= end) {
      setFrame(frameCount - 1);
      setPlaying(false);
      return;
    }
    const k = frameAt(clockTime);
    if (k !== current) setFrame(k);
    requestAnimationFrame(tick);
  }
  playButton.addEventListener('click', () => setPlaying(!playing));
  slider.addEventListener('input', () => {
    setPlaying(false);
    setFrame(Number(slider.value));
  });
  document.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
    if (e.key === ' ') {
      e.preventDefault();
      setPlaying(!playing);
    } else if (e.key === 'ArrowRight' || e.key === 'ArrowLeft') {
      setPlaying(false);
      setFrame(current + (e.key === 'ArrowRight' ? 1 : -1));
    }
  });

  // ---- plots ------------------------------------------------------------------------------
  const palette = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b', '#e377c2', '#7f7f7f'];
  const energyColours = ['#d62728', '#2ca02c', '#141414'];
  const plotsBox = document.getElementById('plots');
  if (data.series.some((s) => s.name !== 'energy')) {
    // the joint plots share their colours: one legend above them
    const legend = document.createElement('div');
    legend.id = 'legend';
    data.joints.forEach((name, j) => {
      const item = document.createElement('span');
      const swatch = document.createElement('i');
      swatch.style.background = palette[j % palette.length];
      item.append(swatch, name);
      legend.appendChild(item);
    });
    plotsBox.appendChild(legend);
  }
  const plots = data.series.map((s) => {
    const canvas = document.createElement('canvas');
    canvas.setAttribute('aria-label', `${s.title} (${s.unit}) against time`);
    canvas.dataset.series = s.name;
    plotsBox.appendChild(canvas);
    const values = f32(s.values);
    const width = s.labels.length;
    let lo = Infinity;
    let hi = -Infinity;
    for (const v of values) {
      lo = Math.min(lo, v);
      hi = Math.max(hi, v);
    }
    if (!(hi - lo > 1e-9 * Math.max(1, Math.abs(hi), Math.abs(lo)))) {
      lo -= 1;
      hi += 1;
    }
    const pad = 0.06 * (hi - lo);
    const plot = { s, canvas, values, width, lo: lo - pad, hi: hi + pad, cache: null, box: null };
    canvas.addEventListener('pointerdown', (e) => {
      canvas.setPointerCapture(e.pointerId);
      seek(plot, e);
    });
    canvas.addEventListener('pointermove', (e) => {
      if (e.buttons & 1) seek(plot, e);
    });
    return plot;
  });
  function seek(plot, e) {
    if (!plot.box) return;
    const rect = plot.canvas.getBoundingClientRect();
    const x = e.clientX - rect.left;
    const t0 = times[0];
    const t1 = times[frameCount - 1];
    const u = Math.max(0, Math.min(1, (x - plot.box.x) / plot.box.w));
    setPlaying(false);
    setFrame(nearestFrame(t0 + u * (t1 - t0)));
  }
  // ticks on a 1-2-5 spacing, the one nearest to `count` intervals
  function ticks(lo, hi, count) {
    const raw = (hi - lo) / Math.max(3, count);
    const decade = Math.pow(10, Math.floor(Math.log10(raw)));
    const steps = [1, 2, 5, 10].map((m) => m * decade);
    const step = steps.reduce((a, b) => (Math.abs(Math.log(b / raw)) < Math.abs(Math.log(a / raw)) ? b : a));
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) out.push(Math.abs(v) < 1e-12 * step ? 0 : v);
    return { values: out, step };
  }
  function label(v, step) {
    const decimals = Math.max(0, Math.min(8, -Math.floor(Math.log10(step) + 1e-9)));
    return v.toFixed(decimals);
  }
  function drawPlot(plot) {
    const dpr = window.devicePixelRatio || 1;
    const w = plot.canvas.clientWidth;
    const h = plot.canvas.clientHeight;
    if (w < 10 || h < 10) return;
    plot.canvas.width = Math.round(w * dpr);
    plot.canvas.height = Math.round(h * dpr);
    const cache = document.createElement('canvas');
    cache.width = plot.canvas.width;
    cache.height = plot.canvas.height;
    const c = cache.getContext('2d');
    c.scale(dpr, dpr);
    c.fillStyle = '#fff';
    c.fillRect(0, 0, w, h);
    const box = { x: 58, y: 22, w: w - 58 - 12, h: h - 22 - 26 };
    plot.box = box;
    const t0 = times[0];
    const t1 = times[frameCount - 1];
    const X = (t) => box.x + ((t - t0) / (t1 - t0)) * box.w;
    const Y = (v) => box.y + box.h - ((v - plot.lo) / (plot.hi - plot.lo)) * box.h;
    plot.X = X;
    plot.Y = Y;
    c.font = '11px system-ui, sans-serif';
    c.strokeStyle = '#e6e6e6';
    c.fillStyle = '#555';
    c.lineWidth = 1;
    const yt = ticks(plot.lo, plot.hi, Math.max(2, Math.floor(box.h / 28)));
    c.textAlign = 'right';
    c.textBaseline = 'middle';
    for (const v of yt.values) {
      const y = Math.round(Y(v)) + 0.5;
      c.beginPath();
      c.moveTo(box.x, y);
      c.lineTo(box.x + box.w, y);
      c.stroke();
      c.fillText(label(v, yt.step), box.x - 5, y);
    }
    const xt = ticks(t0, t1, Math.max(2, Math.floor(box.w / 70)));
    c.textAlign = 'center';
    c.textBaseline = 'top';
    for (const v of xt.values) {
      const x = Math.round(X(v)) + 0.5;
      c.beginPath();
      c.moveTo(x, box.y);
      c.lineTo(x, box.y + box.h);
      c.stroke();
      c.fillText(label(v, xt.step), x, box.y + box.h + 4);
    }
    c.strokeStyle = '#bbb';
    c.strokeRect(box.x + 0.5, box.y + 0.5, box.w, box.h);
    c.fillStyle = '#222';
    c.textAlign = 'left';
    c.textBaseline = 'alphabetic';
    c.font = '600 12px system-ui, sans-serif';
    c.fillText(`${plot.s.title} (${plot.s.unit})`, box.x, 15);
    c.save();
    c.beginPath();
    c.rect(box.x, box.y, box.w, box.h);
    c.clip();
    for (let j = 0; j < plot.width; j++) {
      const colours = plot.s.name === 'energy' ? energyColours : palette;
      c.strokeStyle = colours[j % colours.length];
      c.lineWidth = plot.s.name === 'energy' && j === 2 ? 2 : 1.4;
      c.beginPath();
      for (let k = 0; k < frameCount; k++) {
        const x = X(times[k]);
        const y = Y(plot.values[k * plot.width + j]);
        if (k === 0) c.moveTo(x, y);
        else c.lineTo(x, y);
      }
      c.stroke();
    }
    c.restore();
    if (plot.s.name === 'energy') {
      // its own legend, right of the title (the joint plots share the one above them)
      c.font = '11px system-ui, sans-serif';
      let x = box.x + box.w;
      c.textAlign = 'right';
      for (let j = plot.width - 1; j >= 0; j--) {
        const text = plot.s.labels[j];
        c.fillStyle = '#333';
        c.fillText(text, x, 15);
        x -= c.measureText(text).width + 4;
        c.fillStyle = energyColours[j % energyColours.length];
        c.fillRect(x - 12, 10, 12, 3);
        x -= 20;
      }
    }
    plot.cache = cache;
  }
  function drawCursors() {
    for (const plot of plots) {
      if (!plot.cache) continue;
      const c = plot.canvas.getContext('2d');
      const dpr = window.devicePixelRatio || 1;
      c.setTransform(1, 0, 0, 1, 0, 0);
      c.drawImage(plot.cache, 0, 0);
      c.scale(dpr, dpr);
      const x = plot.X(times[current]);
      c.strokeStyle = 'rgba(20, 20, 20, 0.8)';
      c.lineWidth = 1;
      c.beginPath();
      c.moveTo(x, plot.box.y);
      c.lineTo(x, plot.box.y + plot.box.h);
      c.stroke();
      for (let j = 0; j < plot.width; j++) {
        const colours = plot.s.name === 'energy' ? energyColours : palette;
        c.fillStyle = colours[j % colours.length];
        c.beginPath();
        c.arc(x, plot.Y(plot.values[current * plot.width + j]), 2.5, 0, 2 * Math.PI);
        c.fill();
      }
    }
  }

  // ---- drawing ----------------------------------------------------------------------------
  let renderQueued = false;
  let renders = 0;
  function requestRender() {
    if (renderQueued || !renderer) return;
    renderQueued = true;
    requestAnimationFrame(() => {
      renderQueued = false;
      renderer.render(scene, camera);
      renders += 1;
    });
  }
  function resize() {
    if (renderer) {
      const w = Math.max(1, box.clientWidth);
      const h = Math.max(1, box.clientHeight);
      renderer.setSize(w, h, false);
      camera.aspect = w / h;
      camera.updateProjectionMatrix();
      renderer.render(scene, camera);
      renders += 1;
    }
    plots.forEach(drawPlot);
    drawCursors();
  }
  new ResizeObserver(resize).observe(document.getElementById('main'));

  applyLayers();
  setFrame(0);
  resize();

  // ---- the interface for tests ------------------------------------------------------------
  const worldPosition = (o) => {
    o.updateWorldMatrix(true, false);
    const v = o.getWorldPosition(new THREE.Vector3());
    return [v.x, v.y, v.z];
  };
  // whether an object and all its ancestors are visible and it is in the scene
  const drawn = (o) => {
    for (let p = o; p; p = p.parent) {
      if (!p.visible) return false;
      if (p === scene) return true;
    }
    return false;
  };
  Object.assign(api, {
    nv,
    frameCount,
    times: Array.from(times),
    endEffectorFrame: ee.frame,
    series: data.series.map((s) => s.name),
    /** The moving bodies the scene draws: each in the scene, visible, with a visible mesh. */
    drawnBodies() {
      return bodies
        .filter((g) => {
          let any = false;
          g.traverse((o) => {
            if (o.isMesh && drawn(o) && o.geometry.getAttribute('position').count > 0) any = true;
          });
          return any && drawn(g);
        })
        .map((g) => g.name);
    },
    frame: () => current,
    time: () => times[current],
    setFrame: (k) => setFrame(k),
    playing: () => playing,
    play: () => setPlaying(true),
    pause: () => setPlaying(false),
    /** The end effector's position in the world, read from the scene graph. */
    endEffector: () => worldPosition(tip),
    /** The visual shapes drawn from mesh files. */
    meshShapes: () => {
      let n = 0;
      scene.traverse((o) => {
        if (o.isMesh && meshGeometries.includes(o.geometry) && drawn(o)) n += 1;
      });
      return n;
    },
    /** The plotting area of the plots, in CSS pixels from a plot's left edge. */
    plotBox: () => (plots[0] && plots[0].box ? { x: plots[0].box.x, w: plots[0].box.w } : null),
    renders: () => renders,
    layers: () => ({ ...shown }),
  });
  api.ready = renderer !== undefined;
})();
