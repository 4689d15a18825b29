// fruitcover's trial viewer: draws window.FRUITCOVER_DATA (sim/src/viewer.cpp makes it) with
// three.js and reports what it drew in #state for the browser test. Embedded into every
// viewer.html at build time; `node --check` and node's unit test (sim/test/viewer_js_test.js) run
// on this file in CI.
'use strict';

const FruitcoverViewer = (function () {
  // The voxel keys: three little-endian uint16 per voxel, base64 (viewer.cpp's voxelData), as a
  // Uint16Array in the machine's byte order.
  function decodeVoxelKeys(b64) {
    let bytes;
    if (typeof Uint8Array.fromBase64 === 'function') {
      bytes = Uint8Array.fromBase64(b64);  // native (Chromium 140+, Firefox 133+): a tenth of the loop's time
    } else {
      const text = atob(b64);
      bytes = new Uint8Array(text.length);
      for (let i = 0; i < bytes.length; ++i) bytes[i] = text.charCodeAt(i);
    }
    const little = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;
    if (!little) for (let i = 0; i + 1 < bytes.length; i += 2) { const b = bytes[i]; bytes[i] = bytes[i + 1]; bytes[i + 1] = b; }
    return new Uint16Array(bytes.buffer, bytes.byteOffset, bytes.length >> 1);
  }

  // With a trial's rows, how many voxels of each kind show after motion k; a map alone shows all.
  function upTo(counts, total) {
    return function (k) { return counts && counts.length ? counts[Math.max(0, Math.min(k, counts.length - 1))] : total; };
  }

  function show(D) {
    const state = { step: 0, counts: {} };
    const view = document.getElementById('view');
    const scene = new THREE.Scene();
    scene.background = new THREE.Color(0xf4f4f0);
    const camera = new THREE.PerspectiveCamera(45, view.clientWidth / view.clientHeight, 0.01, 100);
    camera.up.set(0, 0, 1);
    scene.add(new THREE.HemisphereLight(0xffffff, 0x888888, 0.9));
    const sun = new THREE.DirectionalLight(0xffffff, 0.5); sun.position.set(1, -2, 3); scene.add(sun);
    const layers = {};
    function layer(name) { const g = new THREE.Group(); g.name = name; scene.add(g); layers[name] = g; return g; }

    // Voxels: occupied ones as one point cloud (hundreds of thousands stay responsive, also in software
    // WebGL); ROI voxels, a few thousand, as instanced red cubes. The keys (see voxelData) go to WebGL
    // as uint16 positions; the cloud's transform (origin + key × resolution) places them.
    const vox = D.voxels, n = vox.count, plainCount = vox.plain_count, res = vox.resolution, origin = vox.key_origin;
    const keys = decodeVoxelKeys(vox.keys_b64);
    const box = new THREE.Box3();    // what the first view frames: fruit, ROI voxels and the camera path
    const all = new THREE.Box3();
    function bounds(b) { return b ? new THREE.Box3(new THREE.Vector3().fromArray(b[0]), new THREE.Vector3().fromArray(b[1])) : new THREE.Box3(); }
    all.copy(bounds(vox.plain_bounds));
    box.copy(bounds(vox.roi_bounds));
    // With a trial's rows, how many voxels of each kind show after motion k; a map alone shows all.
    const plainUpTo = upTo(vox.plain_up_to, plainCount), roiUpTo = upTo(vox.roi_up_to, n - plainCount);
    const cloudGeometry = new THREE.BufferGeometry();
    cloudGeometry.setAttribute('position', new THREE.BufferAttribute(keys.subarray(0, 3 * plainCount), 3));
    const cloud = new THREE.Points(cloudGeometry, new THREE.PointsMaterial({ color: 0x8a8a80, size: res, sizeAttenuation: true }));
    cloud.position.fromArray(origin); cloud.scale.setScalar(res);
    cloud.frustumCulled = false;  // its bounding sphere would be a pass over every point; the view frames the plants anyway
    layer('occupied voxels').add(cloud);
    let roiMesh = null;
    if (n > plainCount) {
      const s = res * 0.95;
      const mesh = new THREE.InstancedMesh(new THREE.BoxBufferGeometry(s, s, s), new THREE.MeshLambertMaterial({ color: 0xd02020 }), n - plainCount);
      const m = new THREE.Matrix4();
      for (let i = plainCount; i < n; ++i) {
        m.makeTranslation(origin[0] + keys[3 * i] * res, origin[1] + keys[3 * i + 1] * res, origin[2] + keys[3 * i + 2] * res);
        mesh.setMatrixAt(i - plainCount, m);
      }
      layer('ROI voxels').add(mesh); roiMesh = mesh;
    }
    function showMapAt(k) {
      cloudGeometry.setDrawRange(0, plainUpTo(k));
      if (roiMesh) roiMesh.count = roiUpTo(k);
      state.counts.voxels_shown = plainUpTo(k) + roiUpTo(k);
    }
    state.counts.roi_voxels = n - plainCount;
    state.counts.voxels = n;

    // Fruit instances: fitted ellipsoids.
    const inst = layer('fruit instances');
    (D.instances || []).forEach(function (f) {
      const g = new THREE.Mesh(new THREE.SphereBufferGeometry(1, 16, 12),
        new THREE.MeshLambertMaterial({ color: f.fruit_id ? 0xff8c00 : 0x8000ff, transparent: true, opacity: 0.55 }));
      const r = f.rotation, basis = new THREE.Matrix4();
      basis.set(r[0], r[1], r[2], 0, r[3], r[4], r[5], 0, r[6], r[7], r[8], 0, 0, 0, 0, 1);
      g.quaternion.setFromRotationMatrix(basis); g.scale.set(f.axes[0], f.axes[1], f.axes[2]);
      g.position.set(f.center[0], f.center[1], f.center[2]); g.userData = { instance: f }; inst.add(g);
    });
    state.counts.instances = (D.instances || []).length;

    // True fruit boxes: green detected, blue missed; clickable.
    const truthGroup = layer('true fruits'), pickable = [];
    (D.truth || []).forEach(function (f) {
      const size = [0, 1, 2].map(function (k) { return f.box_max[k] - f.box_min[k]; });
      const geometry = new THREE.BoxBufferGeometry(size[0], size[1], size[2]);
      const edges = new THREE.LineSegments(new THREE.EdgesGeometry(geometry),
        new THREE.LineBasicMaterial({ color: f.detected ? 0x10a010 : 0x1040ff }));
      const solid = new THREE.Mesh(geometry, new THREE.MeshBasicMaterial({ visible: false }));
      [edges, solid].forEach(function (o) { o.position.set((f.box_min[0] + f.box_max[0]) / 2, (f.box_min[1] + f.box_max[1]) / 2, (f.box_min[2] + f.box_max[2]) / 2); truthGroup.add(o); });
      solid.userData = { fruit: f }; pickable.push(solid);
      box.expandByPoint(new THREE.Vector3(f.box_min[0], f.box_min[1], f.box_min[2]));
      box.expandByPoint(new THREE.Vector3(f.box_max[0], f.box_max[1], f.box_max[2]));
    });
    state.counts.fruits = (D.truth || []).length;
    state.counts.detected_fruits = (D.truth || []).filter(function (f) { return f.detected; }).length;

    // Camera path and one frustum per viewpoint, by step kind.
    const kinds = { start: 0x202020, roi: 0xe07000, exploration: 0x2060e0, m2s: 0x10a0a0, random: 0x909090, retreat: 0x28a028, sweep: 0x963caa };
    const path = layer('camera path'), frusta = [];
    const T = D.trajectory || {}, steps = (T.step || []).length;
    const points = [];
    for (let i = 0; i < steps; ++i) {
      const p = new THREE.Vector3(T.camera_x[i], T.camera_y[i], T.camera_z[i]);
      points.push(p); box.expandByPoint(p);
      const q = new THREE.Quaternion(T.qx[i], T.qy[i], T.qz[i], T.qw[i]);
      const d = 0.05, w = 0.03, h = 0.022;  // camera body frame: x forward, y left, z up
      const corners = [[d, w, h], [d, -w, h], [d, -w, -h], [d, w, -h]].map(function (c) { return new THREE.Vector3(c[0], c[1], c[2]); });
      const segs = [];
      corners.forEach(function (c, k) { segs.push(new THREE.Vector3(), c, c, corners[(k + 1) % 4]); });
      const g = new THREE.BufferGeometry().setFromPoints(segs);
      const f = new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: kinds[T.kind[i]] !== undefined ? kinds[T.kind[i]] : 0x000000 }));
      f.position.copy(p); f.quaternion.copy(q); path.add(f); frusta.push(f);
    }
    const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints(points), new THREE.LineBasicMaterial({ color: 0x404040 }));
    path.add(line);
    state.counts.viewpoints = steps;

    // The robot: its fixed structure, and the arm's link capsules at the motion the slider shows.
    const R = D.robot || null, robotGroup = layer('robot');
    let armAt = function () {};
    state.counts.robot_structure = 0;
    if (R) {
      R.structure.forEach(function (b) {
        const g = new THREE.BoxBufferGeometry(b.size[0], b.size[1], b.size[2]);
        const filled = b.kind === 'pole' || b.kind === 'rail';  // a gantry's travel is drawn as edges
        const o = filled ? new THREE.Mesh(g, new THREE.MeshLambertMaterial({ color: 0x707070 }))
                         : new THREE.LineSegments(new THREE.EdgesGeometry(g), new THREE.LineBasicMaterial({ color: 0x707070 }));
        o.position.set(b.center[0], b.center[1], b.center[2]); robotGroup.add(o);
        if (b.kind === 'pole') all.expandByPoint(o.position);
        state.counts.robot_structure += 1;
      });
      const arm = new THREE.Group(); robotGroup.add(arm);
      const metal = new THREE.MeshLambertMaterial({ color: 0x9ab0c8 });
      const cylinder = new THREE.CylinderBufferGeometry(1, 1, 1, 16), ball = new THREE.SphereBufferGeometry(1, 16, 12);
      const yAxis = new THREE.Vector3(0, 1, 0);
      // One cylinder and two balls per link, made once and moved by the slider (three r111 has no Group.clear).
      const parts = [];
      const maxLinks = Math.max.apply(null, [0].concat(R.links_by_row.map(function (l) { return l.length; })));
      for (let k = 0; k < maxLinks; ++k) {
        const part = [new THREE.Mesh(cylinder, metal), new THREE.Mesh(ball, metal), new THREE.Mesh(ball, metal)];
        part.forEach(function (m) { arm.add(m); }); parts.push(part);
      }
      armAt = function (k) {
        const links = R.links_by_row[Math.min(k, R.links_by_row.length - 1)] || [];
        parts.forEach(function (part, i) {
          const c = links[i];
          part.forEach(function (m) { m.visible = !!c; });
          if (!c) return;
          const a = new THREE.Vector3(c[0], c[1], c[2]), b = new THREE.Vector3(c[3], c[4], c[5]), d = b.clone().sub(a);
          const body = part[0];
          body.scale.set(c[6], Math.max(d.length(), 1e-6), c[6]);
          body.quaternion.setFromUnitVectors(yAxis, d.length() > 1e-9 ? d.clone().normalize() : yAxis);
          body.position.copy(a).addScaledVector(d, 0.5);
          part[1].scale.setScalar(c[6]); part[1].position.copy(a);
          part[2].scale.setScalar(c[6]); part[2].position.copy(b);
        });
        state.counts.robot_links = links.length;
      };
    }

    // The WebGL context last: the browser's GPU process (in software, SwiftShader) may still be
    // starting, and the page's decoding and scene building above can overlap that start.
    // No multisampling: in software WebGL (SwiftShader, as in VMs and remote desktops) it cost 0.3–0.4 s
    // of the first frame and slows every orbit, for smoother edges on frusta and boxes only.
    const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(view.clientWidth, view.clientHeight);
    view.appendChild(renderer.domElement);

    // Camera framing and controls.
    if (box.isEmpty()) box.copy(all);
    const center = box.isEmpty() ? new THREE.Vector3() : box.getCenter(new THREE.Vector3());
    const extent = box.isEmpty() ? 1 : box.getSize(new THREE.Vector3()).length();
    camera.position.set(center.x + extent * 0.2, center.y - extent * 1.1, center.z + extent * 0.6);
    const controls = new THREE.OrbitControls(camera, renderer.domElement);
    controls.target.copy(center); controls.update();

    // Layer toggles.
    const toggles = document.getElementById('layers');
    Object.keys(layers).forEach(function (name) {
      const label = document.createElement('label'), box = document.createElement('input');
      box.type = 'checkbox'; box.checked = true; box.onchange = function () { layers[name].visible = box.checked; draw(); };
      label.appendChild(box); label.appendChild(document.createTextNode(' ' + name)); toggles.appendChild(label);
    });

    // Metrics: the curve of covered ROI volume and detected fruits against plan duration.
    const M = D.metrics || {}, rows = (M.step || []).length;
    const chart = document.getElementById('chart'), ctx = chart.getContext('2d');
    function drawChart() {
      ctx.clearRect(0, 0, chart.width, chart.height);
      if (!rows) return;
      const tmax = Math.max(1e-6, M.plan_duration_s[rows - 1]), W = chart.width - 30, H = chart.height - 20;
      function X(t) { return 25 + W * t / tmax; }
      [['covered_roi_volume', '#d02020', 1], ['detected_fruits', '#10a010', Math.max(1, M.gt_fruits ? M.gt_fruits[0] : 1)]].forEach(function (c) {
        if (!M[c[0]]) return;
        ctx.strokeStyle = c[1]; ctx.beginPath();
        for (let i = 0; i < rows; ++i) { const x = X(M.plan_duration_s[i]), y = 5 + H * (1 - M[c[0]][i] / c[2]); if (i) ctx.lineTo(x, y); else ctx.moveTo(x, y); }
        ctx.stroke();
      });
      ctx.strokeStyle = '#000'; ctx.beginPath(); const x = X(M.plan_duration_s[Math.min(state.step, rows - 1)]); ctx.moveTo(x, 0); ctx.lineTo(x, H + 5); ctx.stroke();
      ctx.fillStyle = '#333'; ctx.font = '11px sans-serif'; ctx.fillText('plan duration (s) → ' + tmax.toFixed(1), 25, chart.height - 3);
    }

    const slider = document.getElementById('step'), readout = document.getElementById('readout');
    function setStep(k) {
      state.step = Math.max(0, Math.min(k, Math.max(steps, rows) - 1));
      slider.value = state.step;
      frusta.forEach(function (f, i) { f.visible = i <= state.step; });
      showMapAt(state.step);
      armAt(state.step);
      const r = Math.min(state.step, rows - 1);
      state.metrics = {};
      if (rows) Object.keys(M).forEach(function (key) { state.metrics[key] = M[key][r]; });
      state.counts.viewpoints_shown = Math.min(state.step + 1, steps);
      readout.textContent = rows ? ('motion ' + state.step + ' of ' + (rows - 1) + ': plan duration ' + Number(state.metrics.plan_duration_s).toFixed(1) +
        ' s, covered ROI volume ' + Number(state.metrics.covered_roi_volume).toFixed(3) + ', detected fruits ' + state.metrics.detected_fruits +
        ' / ' + state.metrics.gt_fruits) : 'a map (no trial)';
      drawChart(); draw(); report();
    }
    slider.max = Math.max(0, Math.max(steps, rows) - 1);
    slider.oninput = function () { setStep(parseInt(slider.value, 10)); };

    // Clicking a true fruit shows its metrics.
    const ray = new THREE.Raycaster(), info = document.getElementById('fruit');
    renderer.domElement.addEventListener('click', function (e) {
      const r = renderer.domElement.getBoundingClientRect();
      ray.setFromCamera(new THREE.Vector2((e.clientX - r.left) / r.width * 2 - 1, -(e.clientY - r.top) / r.height * 2 + 1), camera);
      const hit = ray.intersectObjects(pickable)[0];
      if (!hit) return;
      const f = hit.object.userData.fruit;
      info.textContent = 'fruit ' + f.id + ' (' + f.plant + '): ' + (f.detected ? 'detected as instance ' + f.instance +
        ', centre error ' + (1000 * f.center_error_m).toFixed(1) + ' mm, volume error ' + (100 * f.volume_error).toFixed(1) + ' %' : 'missed') +
        ', surface seen ' + (100 * f.surface_seen).toFixed(0) + ' %';
    });

    function report() {
      const errors = window.fruitcoverErrors || [];
      window.fruitcoverViewer = { counts: state.counts, step: state.step, metrics: state.metrics, errors: errors, setStep: setStep };
      document.getElementById('state').textContent = JSON.stringify({ counts: state.counts, step: state.step, metrics: state.metrics, errors: errors });
    }
    function draw() { renderer.render(scene, camera); }
    controls.addEventListener('change', draw);
    window.addEventListener('resize', function () {
      camera.aspect = view.clientWidth / view.clientHeight; camera.updateProjectionMatrix(); renderer.setSize(view.clientWidth, view.clientHeight); draw();
    });
    const hash = /step=(\d+)/.exec(window.location.hash);
    setStep(hash ? parseInt(hash[1], 10) : Math.max(steps, rows) - 1);
    requestAnimationFrame(function () {
      draw();
      state.counts.first_frame_ms = Math.round(performance.now());  // from navigation start
      document.body.dataset.ready = '1'; report();
    });
  }

  return { decodeVoxelKeys: decodeVoxelKeys, upTo: upTo, show: show };
})();

if (typeof module !== 'undefined' && module.exports) {
  module.exports = FruitcoverViewer;  // node's unit test
} else {
  FruitcoverViewer.show(window.FRUITCOVER_DATA);
}
