// antik view: draws the scene of the JSON in #antik-data with three.js (the
// global THREE of the bundle before this script). No network: everything the
// page shows is in the page. window.antikView is the handle tests drive.
(function () {
  'use strict';
  const D = JSON.parse(document.getElementById('antik-data').textContent);
  const T = window.THREE;
  T.Object3D.DEFAULT_UP.set(0, 0, 1);

  function bytes(s) {
    const b = atob(s || '');
    const u = new Uint8Array(b.length);
    for (let i = 0; i < b.length; i++) u[i] = b.charCodeAt(i);
    return u;
  }
  const f32 = (s) => { const u = bytes(s); return new Float32Array(u.buffer, 0, u.length >> 2); };
  const u16 = (s) => { const u = bytes(s); return new Uint16Array(u.buffer, 0, u.length >> 1); };
  const u32 = (s) => { const u = bytes(s); return new Uint32Array(u.buffer, 0, u.length >> 2); };
  const srgb = (c) => new T.Color().setRGB(c[0], c[1], c[2], T.SRGBColorSpace);
  const HIT = srgb([0.84, 0.1, 0.1]);
  // viridis, five stops
  const RAMP = [[0.267, 0.005, 0.329], [0.231, 0.322, 0.545], [0.129, 0.569, 0.549],
    [0.369, 0.788, 0.384], [0.992, 0.906, 0.145]];
  function ramp(t) {
    t = Math.min(1, Math.max(0, t)) * (RAMP.length - 1);
    const i = Math.min(RAMP.length - 2, Math.floor(t)), f = t - i;
    return RAMP[i].map((a, k) => a + (RAMP[i + 1][k] - a) * f);
  }
  function setPose(o, p, k) {
    k = k || 0;
    o.position.set(p[k], p[k + 1], p[k + 2]);
    o.quaternion.set(p[k + 3], p[k + 4], p[k + 5], p[k + 6]);
  }

  // ---- the page's frame: panel and canvas
  const el = (tag, attrs, parent) => {
    const e = document.createElement(tag);
    Object.assign(e, attrs || {});
    if (parent) parent.appendChild(e);
    return e;
  };
  const panel = el('div', { id: 'panel' }, document.body);
  el('h1', { textContent: D.title }, panel);
  const info = el('div', { id: 'info' }, panel);
  const nFrames = D.frames.count;
  let slider = null, play = null, label = null;
  if (nFrames > 1) {
    const row = el('div', { className: 'row' }, panel);
    play = el('button', { id: 'play', textContent: '▶', title: 'play' }, row);
    slider = el('input', { id: 'frame', type: 'range', min: 0, max: nFrames - 1, value: 0, step: 1 }, row);
    label = el('span', { id: 'frame-label' }, row);
  }
  let sphereBox = null;
  if (D.spheres && D.spheres.length) {
    const row = el('label', { className: 'row' }, panel);
    sphereBox = el('input', { id: 'show-spheres', type: 'checkbox' }, row);
    row.appendChild(document.createTextNode('collision spheres (' + D.spheres.length + ')'));
  }
  const legend = el('div', { id: 'legend' }, panel);
  const warnList = el('ul', { id: 'warnings' }, panel);
  for (const w of D.warnings) el('li', { textContent: w }, warnList);

  const renderer = new T.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
  renderer.setSize(window.innerWidth, window.innerHeight);
  renderer.domElement.id = 'view';
  document.body.insertBefore(renderer.domElement, panel);
  const scene = new T.Scene();
  scene.background = new T.Color(0xf3f4f6);
  scene.add(new T.HemisphereLight(0xffffff, 0x8d8d8d, 2.2));
  const sun = new T.DirectionalLight(0xffffff, 1.8);
  sun.position.set(2, -3, 5);
  scene.add(sun);

  // ---- geometry
  function geometry(g) {
    let out;
    switch (g.kind) {
      case 'box': out = new T.BoxGeometry(g.size[0], g.size[1], g.size[2]); break;
      case 'sphere': out = new T.SphereGeometry(g.radius, 24, 16); break;
      case 'cylinder': out = new T.CylinderGeometry(g.radius, g.radius, g.length, 24).rotateX(Math.PI / 2); break;
      case 'capsule': out = new T.CapsuleGeometry(g.radius, g.length, 6, 16).rotateX(Math.PI / 2); break;
      case 'mesh': {
        const q = u16(g.pos), p = new Float32Array(q.length);
        for (let i = 0; i < q.length; i++) {
          const a = i % 3;
          p[i] = g.min[a] + (q[i] / 65535) * (g.max[a] - g.min[a]);
        }
        out = new T.BufferGeometry();
        out.setAttribute('position', new T.BufferAttribute(p, 3));
        out.setIndex(new T.BufferAttribute(g.idx16 ? u16(g.idx) : u32(g.idx), 1));
        out.computeVertexNormals();
        break;
      }
      case 'plane': out = new T.PlaneGeometry(1, 1); break;
      default: throw new Error('unknown geometry ' + g.kind);
    }
    return out;
  }

  // ---- the robot: a root at its base, a group per body
  const root = new T.Group();
  setPose(root, D.base);
  scene.add(root);
  const bodies = [];
  for (let k = 0; k < D.bodies; k++) { const b = new T.Group(); root.add(b); bodies.push(b); }
  const partsOf = {};
  const parts = D.parts.map((p) => {
    const color = srgb(p.color);
    const m = new T.Mesh(geometry(p.geometry), new T.MeshStandardMaterial({
      color, roughness: 0.55, metalness: 0.05, flatShading: p.geometry.kind === 'mesh', side: T.DoubleSide }));
    setPose(m, p.pose);
    bodies[p.body].add(m);
    (partsOf[p.link] = partsOf[p.link] || []).push(m);
    m.userData.color = color;
    return m;
  });
  const spheres = (D.spheres || []).map((s) => {
    const m = new T.Mesh(new T.SphereGeometry(s[4], 16, 12), new T.MeshStandardMaterial({
      color: 0x1fa2b8, transparent: true, opacity: 0.4, depthWrite: false }));
    m.position.set(s[1], s[2], s[3]);
    m.userData.link = s[5];
    bodies[s[0]].add(m);
    return m;
  });
  // Spheres hang on their bodies; the toggle shows and hides them one by one.
  const showSpheres = (on) => { for (const s of spheres) s.visible = on; };
  showSpheres(false);

  // ---- the world
  const world = new T.Group();
  scene.add(world);
  const planes = [];
  for (const o of D.world) {
    const plane = o.kind === 'plane';
    const m = new T.Mesh(geometry(o), new T.MeshStandardMaterial({
      color: plane ? 0xb8bec8 : 0x7c8aa0, transparent: true, opacity: plane ? 0.35 : 0.4,
      roughness: 0.8, side: T.DoubleSide, depthWrite: false }));
    setPose(m, o.pose);
    m.name = o.name;
    world.add(m);
    if (plane) planes.push(m);
  }

  // ---- targets: every one a grey dot; a frame's own target (or, with no
  // frame to target map, up to 64 of them) as axes, x red, y green, z blue
  const tp = f32(D.targets.poses), nt = D.targets.count;
  const axes = (t) => {
    const a = new T.AxesHelper(1);
    a.setColors(new T.Color(0xe11d1d), new T.Color(0x16a34a), new T.Color(0x2563eb));
    if (t !== null) setPose(a, tp, 7 * t);
    scene.add(a);
    return a;
  };
  const byFrame = D.frames.target && D.frames.target.length > 0;
  const triads = [];
  if (nt) {
    const g = new T.BufferGeometry();
    const xyz = new Float32Array(3 * nt);
    for (let t = 0; t < nt; t++) xyz.set(tp.subarray(7 * t, 7 * t + 3), 3 * t);
    g.setAttribute('position', new T.BufferAttribute(xyz, 3));
    scene.add(new T.Points(g, new T.PointsMaterial({ color: 0x6b7280, size: 3, sizeAttenuation: false })));
    if (!byFrame) for (let t = 0; t < Math.min(nt, 64); t++) triads.push(axes(t));
  }
  const currentTarget = byFrame ? axes(null) : null;
  const targetPoints = [];
  for (let t = 0; t < nt; t++) targetPoints.push(new T.Vector3(tp[7 * t], tp[7 * t + 1], tp[7 * t + 2]));

  // ---- reach voxels, cut by a plane across y (the half nearer the camera
  // hidden at first, so that the robot inside shows)
  let voxels = null;
  if (D.reach && D.reach.count) {
    const c = f32(D.reach.centers), s = bytes(D.reach.share), n = D.reach.count;
    const side = 0.62 * D.reach.resolution;
    voxels = new T.InstancedMesh(new T.BoxGeometry(side, side, side), new T.MeshLambertMaterial(), n);
    let ylo = Infinity, yhi = -Infinity;
    for (let i = 0; i < n; i++) { ylo = Math.min(ylo, c[3 * i + 1]); yhi = Math.max(yhi, c[3 * i + 1]); }
    const mtx = new T.Matrix4(), col = new T.Color();
    const cut = (y0) => {
      let k = 0;
      for (let i = 0; i < n; i++) {
        if (c[3 * i + 1] < y0) continue;
        mtx.makeTranslation(c[3 * i], c[3 * i + 1], c[3 * i + 2]);
        voxels.setMatrixAt(k, mtx);
        const r = ramp(s[i] / 255);
        voxels.setColorAt(k, col.setRGB(r[0], r[1], r[2], T.SRGBColorSpace));
        k++;
      }
      voxels.count = k;
      voxels.instanceMatrix.needsUpdate = true;
      if (voxels.instanceColor) voxels.instanceColor.needsUpdate = true;
    };
    root.add(voxels);
    legendRamp('share of ' + D.reach.orientations + ' orientations reached (' + n + ' voxels of ' +
      D.reach.resolution + ' m)', '0', '1');
    const row = el('label', { className: 'row' }, legend);
    row.appendChild(document.createTextNode('cut y ≥'));
    const cutter = el('input', { id: 'cut', type: 'range', min: ylo - D.reach.resolution,
      max: yhi, step: D.reach.resolution / 2, value: Math.min(yhi, Math.max(ylo, 0)) }, row);
    cutter.style.flex = '1';
    cutter.addEventListener('input', () => { cut(+cutter.value); render(); });
    cut(+cutter.value);
  }

  // ---- placement heatmap
  let heat = null;
  if (D.place) {
    const P = D.place, nx = P.x.length, ny = P.y.length, e = f32(P.estimate);
    const data = new Uint8Array(4 * nx * ny);
    for (let i = 0; i < nx; i++) {
      for (let j = 0; j < ny; j++) {
        const v = e[i * ny + j], o = 4 * (j * nx + i);
        const c = v < 0 ? [0.6, 0.6, 0.6] : ramp(v);
        data.set([c[0] * 255, c[1] * 255, c[2] * 255, v < 0 ? 90 : 230], o);
      }
    }
    const tex = new T.DataTexture(data, nx, ny, T.RGBAFormat);
    tex.magFilter = T.NearestFilter;
    tex.colorSpace = T.SRGBColorSpace;
    tex.needsUpdate = true;
    const dx = nx > 1 ? P.x[1] - P.x[0] : 0.1, dy = ny > 1 ? P.y[1] - P.y[0] : 0.1;
    const w = P.x[nx - 1] - P.x[0] + dx, h = P.y[ny - 1] - P.y[0] + dy;
    heat = new T.Mesh(new T.PlaneGeometry(w, h), new T.MeshBasicMaterial({ map: tex, transparent: true, side: T.DoubleSide }));
    heat.position.set((P.x[0] + P.x[nx - 1]) / 2, (P.y[0] + P.y[ny - 1]) / 2, 0.001);
    scene.add(heat);
    const b = P.best;
    // The mobile base under a mounted arm: a pedestal up to the arm's base.
    if (D.base[2] > 0.01) {
      const ped = new T.Mesh(new T.CylinderGeometry(0.12, 0.15, D.base[2], 32).rotateX(Math.PI / 2),
        new T.MeshStandardMaterial({ color: 0x4b5563, roughness: 0.7 }));
      ped.position.set(D.base[0], D.base[1], D.base[2] / 2);
      scene.add(ped);
    }
    const arrow = new T.ArrowHelper(new T.Vector3(Math.cos(b[2]), Math.sin(b[2]), 0),
      new T.Vector3(b[0], b[1], 0.01), Math.max(w, h) * 0.12, 0xd62728);
    scene.add(arrow);
    legendRamp('best estimate over yaw and height of the share of tasks reached; best base x ' +
      b[0].toFixed(3) + ', y ' + b[1].toFixed(3) + ', yaw ' + (b[2] * 180 / Math.PI).toFixed(1) +
      '°, confirmed ' + (100 * P.confirmed[0][1]).toFixed(1) + ' %', '0', '1');
  }

  function legendRamp(text, lo, hi) {
    el('div', { textContent: text }, legend);
    el('div', { className: 'ramp' }, legend);
    const ends = el('div', { className: 'ends' }, legend);
    el('span', { textContent: lo }, ends);
    el('span', { textContent: hi }, ends);
  }

  // ---- frames
  const poses = f32(D.frames.poses), qs = f32(D.frames.q);
  const nb = D.bodies, dof = D.joints.length;
  let current = 0;
  const hits = D.frames.collide ? D.frames.collide.filter((c) => c.length).length : 0;
  function setFrame(i) {
    i = Math.max(0, Math.min(nFrames - 1, i | 0));
    current = i;
    for (let k = 0; k < nb; k++) setPose(bodies[k], poses, 7 * (i * nb + k));
    for (const m of parts) m.material.color.copy(m.userData.color);
    const hit = new Set();
    const collide = D.frames.collide;
    for (const s of spheres) s.material.color.setHex(0x1fa2b8);
    if (collide) {
      for (const k of collide[i]) {
        spheres[k].material.color.copy(HIT);
        hit.add(spheres[k].userData.link);
      }
      for (const l of hit) for (const m of partsOf[l] || []) m.material.color.copy(HIT);
    }
    for (const a of triads) a.scale.setScalar(targetSize);
    if (currentTarget) {
      const t = D.frames.target[i];
      currentTarget.visible = t !== null && t !== undefined;
      if (currentTarget.visible) { setPose(currentTarget, tp, 7 * t); currentTarget.scale.setScalar(targetSize * 1.5); }
    }
    const q = Array.from(qs.subarray(i * dof, (i + 1) * dof), (v) => v.toFixed(3)).join(', ');
    info.innerHTML = '';
    const kind = { solutions: 'solution', path: 'waypoint', place: 'task', reach: 'configuration',
      robot: 'configuration' }[D.kind] || 'frame';
    el('div', { textContent: D.robot + ' (' + D.source + ' geometry) — ' + kind + ' ' + (i + 1) + ' of ' +
      nFrames + ': ' + D.frames.labels[i] }, info);
    el('div', { textContent: 'q = [' + q + ']' }, info);
    if (collide) {
      el('div', { textContent: hits + ' of ' + nFrames + ' in collision' }, info);
      el('div', hit.size ? { className: 'hit', textContent: 'in collision: ' + Array.from(hit).join(', ') }
        : { textContent: 'collision-free' }, info);
    }
    if (slider) { slider.value = i; label.textContent = (i + 1) + '/' + nFrames; }
    render();
  }

  // ---- camera: frame everything but the planes
  const camera = new T.PerspectiveCamera(40, window.innerWidth / window.innerHeight, 0.005, 500);
  const controls = new T.OrbitControls(camera, renderer.domElement);
  let targetSize = 0.1;
  function frameAll() {
    // The robot over up to 24 frames spread along the slider.
    const box = new T.Box3();
    const step = Math.max(1, Math.floor(nFrames / 24));
    for (let i = 0; i < nFrames; i += step) {
      for (let k = 0; k < nb; k++) setPose(bodies[k], poses, 7 * (i * nb + k));
      scene.updateMatrixWorld(true);
      box.expandByObject(root);
    }
    // The floor grid at 0, or under what stands below the chain's base (a
    // mobile robot whose chain starts at its torso).
    const fixed = new T.Box3();
    for (const m of parts) if (m.parent === bodies[0]) fixed.expandByObject(m);
    const floor = !fixed.isEmpty() && fixed.min.z < -0.05 ? fixed.min.z : 0;
    for (const o of world.children) if (!planes.includes(o)) box.expandByObject(o);
    for (const p of targetPoints) box.expandByPoint(p);
    if (heat) box.expandByObject(heat);
    if (box.isEmpty()) box.set(new T.Vector3(-1, -1, 0), new T.Vector3(1, 1, 1));
    const c = box.getCenter(new T.Vector3()), r = Math.max(0.05, box.getSize(new T.Vector3()).length() / 2);
    targetSize = Math.max(0.02, r * 0.08);
    for (const p of planes) p.scale.set(6 * r, 6 * r, 1);
    const grid = new T.GridHelper(2 * Math.ceil(2 * r), 2 * Math.ceil(2 * r) * 2, 0xa0a4ab, 0xd0d3d8);
    grid.rotateX(Math.PI / 2);
    grid.position.set(Math.round(c.x), Math.round(c.y), floor);
    scene.add(grid);
    // From the side of the robot away from the obstacles, when there are any.
    const dir = new T.Vector3(1.5, -1.9, 1.05).normalize();
    const solid = world.children.filter((o) => !planes.includes(o));
    if (solid.length) {
      const away = root.position.clone();
      for (const o of solid) away.addScaledVector(o.position, -1 / solid.length);
      away.z = 0;
      if (away.length() > 1e-6) {
        away.normalize().applyAxisAngle(new T.Vector3(0, 0, 1), -0.6);
        dir.set(away.x, away.y, 0.75).normalize();
      }
    }
    const d = r / Math.sin((camera.fov * Math.PI) / 360) * 0.9;
    camera.position.copy(c).addScaledVector(dir, d);
    camera.near = d / 200; camera.far = d * 20;
    shift();
    controls.target.copy(c);
    controls.update();
  }
  // The scene's centre moved right, clear of the panel, where the window is wide.
  function shift() {
    const w = window.innerWidth, h = window.innerHeight, off = panel.offsetWidth + 16;
    if (w > 1.6 * off) camera.setViewOffset(w, h, -off / 2, 0, w, h);
    else camera.clearViewOffset();
    camera.updateProjectionMatrix();
  }
  function render() { renderer.render(scene, camera); }
  controls.addEventListener('change', render);
  window.addEventListener('resize', () => {
    camera.aspect = window.innerWidth / window.innerHeight;
    shift();
    renderer.setSize(window.innerWidth, window.innerHeight);
    render();
  });
  frameAll();

  // ---- controls
  let timer = null;
  if (slider) {
    slider.addEventListener('input', () => setFrame(+slider.value));
    play.addEventListener('click', () => {
      if (timer) { clearInterval(timer); timer = null; play.textContent = '▶'; return; }
      play.textContent = '❚❚';
      timer = setInterval(() => setFrame((current + 1) % nFrames), Math.min(500, Math.max(30, 4000 / nFrames)));
    });
  }
  if (sphereBox) sphereBox.addEventListener('change', () => { showSpheres(sphereBox.checked); render(); });
  setFrame(0);
  window.antikView = {
    frames: nFrames,
    setFrame,
    showSpheres: (on) => { if (sphereBox) sphereBox.checked = on; showSpheres(on); render(); },
    showRobot: (on) => { for (const m of parts) m.visible = on; render(); },
    warnings: D.warnings,
    robotColor: D.parts.length ? D.parts[D.parts.length - 1].color : null,
    ready: true,
  };
  document.body.dataset.ready = '1';
})();
