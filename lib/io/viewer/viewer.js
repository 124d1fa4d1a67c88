// graspmap view (docs/viewer.md): the object, the valid voxels coloured by epsilon or s_ricr (the
// paper's Fig. 1), the poses of a clicked voxel and replayed trajectories, with three.js r111
// (classic scripts: module scripts and fetch() do not work from file://).
//
// URL parameters: ?voxel=i,j,k selects a voxel, ?pose=N a pose (and its voxel), ?color=ricr
// (or holds, robustness: with physics results, `graspmap view --physics`), ?threshold=EPS. When the first frame is drawn, #status carries data-ready="1", data-voxels (the
// valid voxels read), data-shown (those drawn: at or above data-threshold and not cut away by
// data-section, "y:0.016" hides centres with y < 0.016), data-poses, data-drawn (pixels that differ
// from the background); the console says "graspmap-view ready ...". #selection carries data-voxel,
// data-poses and data-pose, each row of its table data-pose and data-epsilon.
(function () {
  'use strict';
  var status = document.getElementById('status');

  // Every string that comes from a file (hand, finger, object and trajectory names, provenance) is
  // text, never markup: maps and meshes are shared between labs. Markup of this script's own is
  // built around text(...) of those strings.
  function text(s) {
    return String(s).replace(/[&<>"']/g, function (c) {
      return { '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[c];
    });
  }

  function fail(message) {
    status.dataset.error = message;
    status.textContent = 'error: ' + message;
    console.error('graspmap-view error: ' + message);
  }

  if (typeof THREE === 'undefined') return fail('three.min.js did not load');
  if (typeof THREE.OrbitControls === 'undefined') return fail('OrbitControls.js did not load');
  if (!window.GRASPMAP_VIEW) return fail('data.js did not load');
  var H = window.GRASPMAP_VIEW.header;
  if (H.format !== 'graspmap-view 1') return fail('data.js has format "' + H.format + '", this page reads "graspmap-view 1"');

  // ---- the binary block: little-endian typed arrays at the offsets the header lists ----
  var raw = atob(window.GRASPMAP_VIEW.data);
  if (raw.length !== H.bytes) return fail('data.js holds ' + raw.length + ' bytes, its header says ' + H.bytes);
  var buffer = new ArrayBuffer(raw.length), bytes = new Uint8Array(buffer);
  for (var b = 0; b < raw.length; ++b) bytes[b] = raw.charCodeAt(b);
  var kinds = { f32: Float32Array, u32: Uint32Array, i32: Int32Array, u8: Uint8Array };
  var A = {};
  H.arrays.forEach(function (a) {
    A[a.name] = { data: new kinds[a.type](buffer, a.offset, a.count * a.components), n: a.components, count: a.count };
  });

  var V = H.valid_voxels, sigma = H.grid.sigma, F = H.fingers.length;
  var dofs = H.finger_dofs.reduce(function (s, d) { return s + d; }, 0);
  var zoneNames = ['outer', 'interpolation', 'buffer', 'autonomous', 'grasp'];
  var zoneColors = [0x9e9e9e, 0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728];
  var fingerColors = [0xe6194b, 0x3cb44b, 0x4363d8, 0xf58231, 0x911eb4, 0x42d4f4];

  // The colour ramp of `graspmap export --ply`: blue -> cyan -> green -> yellow -> red.
  function ramp(t) {
    t = Math.min(1, Math.max(0, t));
    var c = function (x) { return Math.min(1, Math.max(0, 1.5 - Math.abs(4 * t - x))); };
    return [c(3), c(2), c(1)];
  }
  function num(x, digits) { return Number(x).toPrecision(digits || 4); }
  function param(name) { return new URLSearchParams(window.location.search).get(name); }

  // ---- scene, camera (z up: the object frame with gravity along -z by default) ----
  var container = document.getElementById('view');
  var renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(window.innerWidth, window.innerHeight);
  renderer.setClearColor(0xffffff, 1);
  container.appendChild(renderer.domElement);
  var scene = new THREE.Scene();
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  var sun = new THREE.DirectionalLight(0xffffff, 0.6);
  sun.position.set(1, -1.5, 2);
  scene.add(sun);
  var fill = new THREE.DirectionalLight(0xffffff, 0.25);
  fill.position.set(-1, 1, -0.5);
  scene.add(fill);

  var o = H.object;
  var center = new THREE.Vector3().fromArray(o.bbox_min).add(new THREE.Vector3().fromArray(o.bbox_max)).multiplyScalar(0.5);
  var extent = Math.max(H.grid.dims[0], H.grid.dims[1], H.grid.dims[2]) * sigma;
  var camera = new THREE.PerspectiveCamera(40, window.innerWidth / window.innerHeight, extent / 200, extent * 20);
  camera.up.set(0, 0, 1);
  camera.position.copy(center).add(new THREE.Vector3(1.1, -1.5, 0.9).multiplyScalar(extent * 0.75));
  var controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(center);
  controls.update();

  // ---- the object: its mesh, or the map's surface samples ----
  if (A.mesh_vertices) {
    var g = new THREE.BufferGeometry();
    g.addAttribute('position', new THREE.BufferAttribute(A.mesh_vertices.data, 3));
    g.setIndex(new THREE.BufferAttribute(A.mesh_faces.data, 1));
    g.computeVertexNormals();
    scene.add(new THREE.Mesh(g, new THREE.MeshLambertMaterial({ color: 0xc8c0b4, side: THREE.DoubleSide })));
  } else {
    var sg = new THREE.BufferGeometry();
    sg.addAttribute('position', new THREE.BufferAttribute(A.sample_points.data, 3));
    scene.add(new THREE.Points(sg, new THREE.PointsMaterial({ color: 0x6d6257, size: 3, sizeAttenuation: false })));
  }
  scene.add(new THREE.AxesHelper(extent * 0.08));

  // ---- valid voxels: one instanced cube each, coloured per instance ----
  // A per-instance 'color' attribute with vertexColors makes the standard material read one colour
  // per cube (three.js r111 has no instanceColor yet).
  var cube = new THREE.BoxBufferGeometry(sigma * 0.6, sigma * 0.6, sigma * 0.6);
  var instanceColor = new THREE.InstancedBufferAttribute(new Float32Array(Math.max(V, 1) * 3), 3);
  cube.addAttribute('color', instanceColor);
  var voxelMaterial = new THREE.MeshLambertMaterial({ vertexColors: THREE.VertexColors });
  var voxels = new THREE.InstancedMesh(cube, voxelMaterial, Math.max(V, 1));
  var shownVoxel = new Int32Array(Math.max(V, 1));  // instance -> valid voxel
  scene.add(voxels);

  var colorSelect = document.getElementById('color'), slider = document.getElementById('threshold');
  var epsMax = H.epsilon_range[1];
  if (H.physics) {  // physics results: colour by the fraction that holds and by robustness
    [['holds', 'holding fraction of the checked poses'], ['robustness', 'robustness of the most robust pose']]
      .forEach(function (o) {
        var opt = document.createElement('option');
        opt.value = o[0];
        opt.textContent = o[1];
        colorSelect.appendChild(opt);
      });
  }
  var colorParam = param('color');
  if (colorParam === 'ricr' || (H.physics && (colorParam === 'holds' || colorParam === 'robustness'))) colorSelect.value = colorParam;
  if (param('threshold') !== null && epsMax > 0) slider.value = String(Math.round(1000 * Number(param('threshold')) / epsMax));

  function threshold() { return epsMax * Number(slider.value) / 1000; }

  // The section: voxels on the camera's side of a plane normal to x, y or z are hidden, so that the
  // object and the inside of the voxel shell can be seen (default: y at the centre of mass).
  var sectionAxis = document.getElementById('section-axis'), sectionSlider = document.getElementById('section');
  var gridLo = H.grid.origin, gridHi = [0, 1, 2].map(function (a) { return H.grid.origin[a] + H.grid.dims[a] * sigma; });
  if (param('section') !== null) sectionAxis.value = param('section');
  function sectionPlane() {
    var a = { x: 0, y: 1, z: 2 }[sectionAxis.value];
    if (a === undefined) return null;
    return { axis: a, at: gridLo[a] + (gridHi[a] - gridLo[a]) * Number(sectionSlider.value) / 1000 };
  }
  function resetSection() {
    var a = { x: 0, y: 1, z: 2 }[sectionAxis.value];
    if (a !== undefined) sectionSlider.value = String(Math.round(1000 * (o.center_of_mass[a] - gridLo[a]) / (gridHi[a] - gridLo[a])));
    sectionSlider.disabled = a === undefined;
  }
  resetSection();

  function drawLegend(name, lo, hi) {
    var c = document.getElementById('legend'), ctx = c.getContext('2d');
    for (var x = 0; x < c.width; ++x) {
      var rgb = ramp(x / (c.width - 1));
      ctx.fillStyle = 'rgb(' + rgb.map(function (v) { return Math.round(255 * v); }).join(',') + ')';
      ctx.fillRect(x, 0, 1, c.height);
    }
    document.getElementById('legend-min').textContent = num(lo, 3);
    document.getElementById('legend-max').textContent = num(hi, 3);
    document.getElementById('legend-name').textContent = name;
  }

  function refreshVoxels() {
    var mode = colorSelect.value, thr = threshold();
    var values = { ricr: A.voxel_ricr, holds: A.voxel_holds, robustness: A.voxel_robustness }[mode] || A.voxel_epsilon;
    values = values.data;
    var hi = mode === 'ricr' ? H.ricr_range[1] : mode === 'epsilon' ? epsMax : 1, lo = 0;
    var labelled = mode === 'holds' || mode === 'robustness';  // -1: not checked, drawn grey
    var m = new THREE.Matrix4(), n = 0, c = A.voxel_center.data, cut = sectionPlane();
    for (var v = 0; v < V; ++v) {
      if (A.voxel_epsilon.data[v] < thr) continue;
      if (cut && c[3 * v + cut.axis] < cut.at) continue;
      m.makeTranslation(c[3 * v], c[3 * v + 1], c[3 * v + 2]);
      voxels.setMatrixAt(n, m);
      var rgb = labelled && values[v] < 0 ? [0.55, 0.55, 0.55] : ramp(hi > lo ? (values[v] - lo) / (hi - lo) : 0);
      instanceColor.setXYZ(n, rgb[0], rgb[1], rgb[2]);
      shownVoxel[n] = v;
      ++n;
    }
    voxels.count = n;
    voxels.instanceMatrix.needsUpdate = true;
    instanceColor.needsUpdate = true;
    document.getElementById('threshold-value').textContent = num(thr, 3);
    document.getElementById('shown').textContent = n + ' of ' + V + ' valid voxels shown';
    drawLegend({ ricr: 's_ricr (samples)', holds: 'holds (grey: not checked)', robustness: 'robustness (grey: none)' }[mode] ||
      '\u03b5', lo, hi);
    status.dataset.color = mode;
    status.dataset.shown = String(n);
    status.dataset.threshold = String(thr);
    status.dataset.section = cut ? 'xyz'[cut.axis] + ':' + cut.at : 'none';
  }

  // ---- the poses of the selected voxel ----
  var selection = new THREE.Group();
  scene.add(selection);
  var voxelByIjk = {};
  for (var v = 0; v < V; ++v)
    voxelByIjk[A.voxel_ijk.data[3 * v] + ',' + A.voxel_ijk.data[3 * v + 1] + ',' + A.voxel_ijk.data[3 * v + 2]] = v;

  function poseFrame(p, length, group) {
    var pos = new THREE.Vector3().fromArray(A.pose_position.data, 3 * p);
    var q = A.pose_orientation.data;
    var quat = new THREE.Quaternion(q[4 * p + 1], q[4 * p + 2], q[4 * p + 3], q[4 * p]);  // stored w first
    var axes = new THREE.AxesHelper(length);
    axes.position.copy(pos);
    axes.quaternion.copy(quat);
    group.add(axes);
    var tcp = new THREE.Vector3().fromArray(A.pose_tcp.data, 3 * p);
    var dot = new THREE.Mesh(new THREE.SphereBufferGeometry(sigma * 0.08, 10, 8), new THREE.MeshBasicMaterial({ color: 0x000000 }));
    dot.position.copy(tcp);
    group.add(dot);
    var link = new THREE.BufferGeometry().setFromPoints([pos, tcp]);
    group.add(new THREE.Line(link, new THREE.LineBasicMaterial({ color: 0x555555 })));
    return tcp;
  }

  // The pose's reachable ICRs: each finger's region samples as points in the finger's colour.
  function poseRegions(p, group) {
    if (!A.pose_region || !A.pose_ricr) return;
    var at = A.pose_region_first.data[p];
    for (var f = 0; f < F; ++f) {
      var n = A.pose_ricr.data[F * p + f], xyz = new Float32Array(3 * n);
      for (var k = 0; k < n; ++k) {
        var s = A.pose_region.data[at + k];
        for (var a = 0; a < 3; ++a) xyz[3 * k + a] = A.region_points.data[3 * s + a];
      }
      at += n;
      var g = new THREE.BufferGeometry();
      g.addAttribute('position', new THREE.BufferAttribute(xyz, 3));
      group.add(new THREE.Points(g, new THREE.PointsMaterial({ color: fingerColors[f % fingerColors.length], size: sigma * 0.06 })));
    }
  }

  function poseContacts(p, tcp, group) {
    if (!A.pose_contacts) return;
    poseRegions(p, group);
    for (var f = 0; f < F; ++f) {
      var s = A.pose_contacts.data[F * p + f];
      var at = new THREE.Vector3().fromArray(A.sample_points.data, 3 * s);
      var ball = new THREE.Mesh(new THREE.SphereBufferGeometry(sigma * 0.12, 14, 10),
        new THREE.MeshLambertMaterial({ color: fingerColors[f % fingerColors.length] }));
      ball.position.copy(at);
      group.add(ball);
      var line = new THREE.BufferGeometry().setFromPoints([tcp, at]);
      group.add(new THREE.Line(line, new THREE.LineBasicMaterial({ color: fingerColors[f % fingerColors.length] })));
    }
  }

  function clearGroup(g) {
    while (g.children.length) {
      var c = g.children.pop();
      if (c.geometry) c.geometry.dispose();
    }
  }

  var selectionDiv = document.getElementById('selection');
  var chosenPose = -1;

  function select(v, pose) {
    clearGroup(selection);
    var first = A.voxel_first.data[v], count = A.voxel_count.data[v];
    if (pose === undefined || pose < first || pose >= first + count) {
      pose = first;  // the best epsilon of the voxel
      for (var p = first; p < first + count; ++p) if (A.pose_epsilon.data[p] > A.pose_epsilon.data[pose]) pose = p;
    }
    chosenPose = pose;
    var c = new THREE.Vector3().fromArray(A.voxel_center.data, 3 * v);
    var box = new THREE.LineSegments(new THREE.EdgesGeometry(new THREE.BoxBufferGeometry(sigma, sigma, sigma)),
      new THREE.LineBasicMaterial({ color: 0x000000 }));
    box.position.copy(c);
    selection.add(box);
    for (var q = first; q < first + count; ++q) {
      var tcp = poseFrame(q, q === pose ? sigma * 1.6 : sigma * 0.8, selection);
      if (q === pose) poseContacts(q, tcp, selection);
    }
    var ijk = [A.voxel_ijk.data[3 * v], A.voxel_ijk.data[3 * v + 1], A.voxel_ijk.data[3 * v + 2]].join(',');
    var html = '<b>voxel (' + ijk + ')</b>, centre (' + [c.x, c.y, c.z].map(function (x) { return num(x, 4); }).join(', ') +
      ') m, ' + count + ' pose' + (count === 1 ? '' : 's') + '<table><tr><th>pose</th><th>&epsilon;</th>';
    for (var f = 0; f < F; ++f)
      html += '<th><span class="swatch" style="background:#' + fingerColors[f % fingerColors.length].toString(16).padStart(6, '0') +
        '"></span>' + text(H.fingers[f]) + '</th>';
    if (A.pose_holds) html += '<th>holds</th><th>robust</th>';
    html += '</tr>';
    for (var r = first; r < first + count; ++r) {
      html += '<tr class="pose' + (r === pose ? ' chosen' : '') + '" data-pose="' + r + '" data-epsilon="' + A.pose_epsilon.data[r] +
        (A.pose_holds ? '" data-holds="' + A.pose_holds.data[r] : '') + '"><td>' + r + '</td><td>' + num(A.pose_epsilon.data[r], 4) + '</td>';
      for (var f2 = 0; f2 < F; ++f2) html += '<td>' + (A.pose_ricr ? A.pose_ricr.data[F * r + f2] : '') + '</td>';
      if (A.pose_holds) {
        var h = A.pose_holds.data[r], rb = A.pose_robustness.data[r];
        html += '<td>' + (h < 0 ? '\u2013' : h ? 'yes' : 'no') + '</td><td>' +
          (rb < 0 ? '\u2013' : num(rb, 2)) + '</td>';
      }
      html += '</tr>';
    }
    html += '</table><div class="hint">columns per finger: reachable ICR size (samples)</div>';
    html += '<div id="pose-detail">' + poseDetail(pose) + '</div>';
    selectionDiv.innerHTML = html;
    selectionDiv.dataset.voxel = ijk;
    selectionDiv.dataset.poses = String(count);
    selectionDiv.dataset.pose = String(pose);
    Array.prototype.forEach.call(selectionDiv.querySelectorAll('tr.pose'), function (row) {
      row.addEventListener('click', function () { select(v, Number(row.dataset.pose)); render(); });
    });
  }

  function poseDetail(p) {
    var pos = A.pose_position.data, q = A.pose_orientation.data;
    var lines = ['<b>pose ' + p + '</b>: &epsilon; ' + num(A.pose_epsilon.data[p], 6),
      'hand frame (' + [0, 1, 2].map(function (a) { return num(pos[3 * p + a], 5); }).join(', ') + ') m',
      'q (w, x, y, z) (' + [0, 1, 2, 3].map(function (a) { return num(q[4 * p + a], 5); }).join(', ') + ')'];
    if (A.pose_q_goal) {
      var qs = [];
      for (var d = 0; d < dofs; ++d) qs.push(num(A.pose_q_goal.data[dofs * p + d], 3));
      lines.push('q_goal (rad) ' + qs.join(' '));
    }
    if (A.pose_contacts) {
      for (var f = 0; f < F; ++f) {
        var s = A.pose_contacts.data[F * p + f];
        lines.push(text(H.fingers[f]) + ' contact (' + [0, 1, 2].map(function (a) { return num(A.sample_points.data[3 * s + a], 4); }).join(', ') +
          ') m, ICR ' + A.pose_ricr.data[F * p + f] + ' samples, ' + num(A.pose_area.data[F * p + f] * 1e4, 3) + ' cm\u00b2');
      }
    }
    return lines.join('<br>');
  }

  // ---- replayed trajectories: the TCP path coloured by fixture zone ----
  var zonesDiv = document.getElementById('zones');
  if (H.trajectories.length) {
    var legend = 'trajectories: ' + H.trajectories.map(function (t) { return text(t.name) + ' (' + t.steps + ' steps, ' + num(t.duration, 3) + ' s)'; }).join(', ') + '<br>';
    zoneNames.forEach(function (z, i) {
      legend += '<span class="swatch" style="background:#' + zoneColors[i].toString(16).padStart(6, '0') + '"></span>' + z;
    });
    zonesDiv.innerHTML = legend;
  }
  H.trajectories.forEach(function (t, k) {
    var tcp = A['trajectory' + k + '_tcp'].data, zone = A['trajectory' + k + '_zone'].data;
    var colors = new Float32Array(3 * t.steps), col = new THREE.Color();
    for (var i = 0; i < t.steps; ++i) {
      col.setHex(zoneColors[Math.min(zone[i], 4)]);
      colors[3 * i] = col.r; colors[3 * i + 1] = col.g; colors[3 * i + 2] = col.b;
    }
    var thin = new THREE.BufferGeometry();
    thin.addAttribute('position', new THREE.BufferAttribute(tcp, 3));
    thin.addAttribute('color', new THREE.BufferAttribute(colors, 3));
    scene.add(new THREE.Line(thin, new THREE.LineBasicMaterial({ vertexColors: THREE.VertexColors })));
    // WebGL draws lines one pixel wide: a tube per run of steps in one zone makes the path visible.
    var start = 0;
    for (var i2 = 1; i2 <= t.steps; ++i2) {
      if (i2 < t.steps && zone[i2] === zone[start]) continue;
      var pts = [], stride = Math.max(1, Math.floor((i2 - start) / 200));
      for (var j = start; j < i2; j += stride) pts.push(new THREE.Vector3().fromArray(tcp, 3 * j));
      pts.push(new THREE.Vector3().fromArray(tcp, 3 * Math.min(i2, t.steps - 1)));
      if (pts.length >= 2) {
        var tube = new THREE.TubeBufferGeometry(new THREE.CatmullRomCurve3(pts, false, 'centripetal'), 4 * pts.length, sigma * 0.07, 6, false);
        scene.add(new THREE.Mesh(tube, new THREE.MeshLambertMaterial({ color: zoneColors[Math.min(zone[start], 4)] })));
      }
      start = i2;
    }
    if (t.final_target >= 0) {  // the grasp the fixture led to
      var goal = new THREE.Group();
      poseContacts(t.final_target, poseFrame(t.final_target, sigma * 1.6, goal), goal);
      scene.add(goal);
    }
  });

  // ---- interaction ----
  var raycaster = new THREE.Raycaster(), mouse = new THREE.Vector2(), downAt = null;
  renderer.domElement.addEventListener('pointerdown', function (e) { downAt = [e.clientX, e.clientY]; });
  renderer.domElement.addEventListener('pointerup', function (e) {
    if (!downAt || Math.abs(e.clientX - downAt[0]) + Math.abs(e.clientY - downAt[1]) > 4) return;  // a drag
    var r = renderer.domElement.getBoundingClientRect();
    mouse.set(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
    raycaster.setFromCamera(mouse, camera);
    var hits = raycaster.intersectObject(voxels);
    if (hits.length) { select(shownVoxel[hits[0].instanceId]); render(); }
  });
  colorSelect.addEventListener('change', function () { refreshVoxels(); render(); });
  slider.addEventListener('input', function () { refreshVoxels(); render(); });
  sectionAxis.addEventListener('change', function () { resetSection(); refreshVoxels(); render(); });
  sectionSlider.addEventListener('input', function () { refreshVoxels(); render(); });
  controls.addEventListener('change', render);
  window.addEventListener('resize', function () {
    camera.aspect = window.innerWidth / window.innerHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(window.innerWidth, window.innerHeight);
    render();
  });

  function render() { renderer.render(scene, camera); }

  // ---- start: summary, URL selection, first frame, then report what was drawn ----
  document.title = 'graspmap view: ' + H.title;
  document.getElementById('title').textContent = H.title;
  document.getElementById('summary').innerHTML = H.valid_voxels + ' valid voxels of ' + H.voxels + ', ' + H.poses + ' poses; \u03c3 ' +
    num(sigma, 3) + ' m; \u03b5 ' + num(H.epsilon_range[0], 3) + ' .. ' + num(H.epsilon_range[1], 3) + '<br>hand ' + text(H.hand.name) +
    ' (' + H.fingers.map(text).join(', ') + '), object ' + (o.mesh ? 'mesh' : o.samples + ' surface samples') +
    '<br><span class="hint">' + H.provenance.filter(function (kv) { return kv[0] === 'object.file' || kv[0] === 'generate.orientations'; })
      .map(function (kv) { return text(kv[0] + ' ' + kv[1]); }).join(', ') + '</span>';
  refreshVoxels();
  var wantPose = param('pose'), wantVoxel = param('voxel');
  if (wantPose !== null) {
    var pn = Number(wantPose);
    for (var w = 0; w < V; ++w) {
      var f0 = A.voxel_first.data[w];
      if (pn >= f0 && pn < f0 + A.voxel_count.data[w]) { select(w, pn); break; }
    }
    if (chosenPose !== pn) fail('?pose=' + wantPose + ' is not a pose of this map (' + H.poses + ' poses)');
  } else if (wantVoxel !== null) {
    if (wantVoxel in voxelByIjk) select(voxelByIjk[wantVoxel]);
    else fail('?voxel=' + wantVoxel + ' is not a valid voxel of this map');
  }
  render();

  var gl = renderer.getContext(), w2 = gl.drawingBufferWidth, h2 = gl.drawingBufferHeight;
  var pixels = new Uint8Array(4 * w2 * h2), drawn = 0;
  gl.readPixels(0, 0, w2, h2, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
  for (var i = 0; i < w2 * h2; ++i)
    if (pixels[4 * i] !== 255 || pixels[4 * i + 1] !== 255 || pixels[4 * i + 2] !== 255) ++drawn;
  status.dataset.voxels = String(V);
  status.dataset.poses = String(H.poses);
  status.dataset.drawn = String(drawn);
  if (!status.dataset.error) {
    status.dataset.ready = '1';
    status.textContent = V + ' voxels, ' + H.poses + ' poses';
  }
  console.log('graspmap-view ready voxels=' + V + ' shown=' + status.dataset.shown + ' poses=' + H.poses + ' drawn=' + drawn);
})();
