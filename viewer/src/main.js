// regard's web viewer: a study's heat-mapped scenes (the GLBs regard run writes, each target's
// Attention Texture as an emissive layer over its own material) in three.js. One classic script
// (no modules, no fetch), so a page works straight from the file system as from any web server:
// the page sets window.REGARD_VIEWER (the views, colour scales and each object's figures) and
// every view's GLB arrives as a script of its own, data/<n>.js, calling regardViewerData(n, base64).
//
// What a reader can do: orbit (drag), zoom (wheel), pan (right drag); switch between the views
// (subgroups, differences, participants); switch the heat map off to see the original materials;
// click an object for its figures. The camera stays where it is across views, so two subgroups are
// compared from the same point of view.
//
// Until a view's scene and textures are in, an indicator over the canvas says what is loading and
// how far along it is (requested, arrived, decoded).
//
// For tests, window.regardViewer: state ('loading', 'ready', 'error'), view, heat, setView(key),
// setHeat(on), screenOf(objectName) -> {x, y} in CSS pixels of the canvas centre of that object,
// errors (messages).
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const config = window.REGARD_VIEWER;
const api = (window.regardViewer = { state: 'loading', view: null, heat: true, errors: [] });

// The loading indicator over the canvas: what is coming and how far along it is (a view's data is
// requested, arrives, is decoded with its textures), until the scene is drawn.
function loading(text, share) {
  const box = document.getElementById('loading');
  if (!box) return;
  box.hidden = text === null;
  if (text === null) return;
  document.getElementById('loading-text').textContent = text;
  document.getElementById('loading-fill').style.width = Math.round(100 * share) + '%';
}

function fail(message) {
  loading(null);
  api.state = 'error';
  api.errors.push(message);
  const box = document.getElementById('message');
  if (box) {
    box.textContent = message;
    box.hidden = false;
  }
}

function escapeHtml(s) {
  return String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c]);
}

function format(v, digits) {
  return v === null || v === undefined || Number.isNaN(v) ? '–' : Number(v).toFixed(digits);
}

if (!config) {
  fail('This page has no views (window.REGARD_VIEWER is missing): open a viewer.html that regard run wrote.');
} else {
  start();
}

function start() {
  const canvas = document.getElementById('scene');
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.outputColorSpace = THREE.SRGBColorSpace;
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f4f4);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x808080, 1.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.0);
  sun.position.set(1, 3, 2);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
  const controls = new OrbitControls(camera, canvas);
  controls.addEventListener('change', draw);
  let content = null; // the current view's glTF scene
  let framed = false;
  const loaded = new Map(); // view key -> glTF scene
  const pending = new Map(); // view key -> [resolve, reject]

  function resize() {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.round(w * renderer.getPixelRatio()) || canvas.height !== Math.round(h * renderer.getPixelRatio())) {
      renderer.setSize(w, h, false);
      camera.aspect = w / Math.max(1, h);
      camera.updateProjectionMatrix();
    }
  }
  function draw() {
    resize();
    renderer.render(scene, camera);
  }
  window.addEventListener('resize', draw);

  // A view's GLB: its data script is added on first use; it calls regardViewerData.
  window.regardViewerData = (key, base64) => {
    const done = pending.get(key);
    if (!done) return;
    pending.delete(key);
    const view = config.views.find((v) => v.key === key);
    loading('Decoding ' + (view ? view.label : key) + ' and its heat maps…', 0.7);
    const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
    new GLTFLoader().parse(bytes.buffer, '', (gltf) => {
      const root = gltf.scene;
      root.traverse((o) => {
        if (!o.isMesh) return;
        for (const m of Array.isArray(o.material) ? o.material : [o.material]) {
          m.userData.heatMap = m.emissiveMap || null;
          m.userData.heatColor = m.emissive ? m.emissive.clone() : null;
          m.userData.baseColor = m.color ? m.color.clone() : null;
          greyable(m);
        }
      });
      loaded.set(key, root);
      done[0](root);
    }, (e) => done[1](new Error('view ' + key + ': the scene does not load (' + (e && e.message ? e.message : e) + ')')));
  };
  function load(view) {
    if (loaded.has(view.key)) return Promise.resolve(loaded.get(view.key));
    const mb = view.bytes ? ', ' + (view.bytes / 1e6).toFixed(1) + ' MB' : '';
    loading('Loading ' + view.label + mb + '…', 0.15);
    return new Promise((resolve, reject) => {
      pending.set(view.key, [resolve, reject]);
      const s = document.createElement('script');
      s.src = config.base + 'data/' + view.data + '.js';
      s.onerror = () => reject(new Error('view ' + view.key + ': ' + s.src + ' does not load'));
      document.head.appendChild(s);
    });
  }

  // A material that can be drawn in grey (its base colour and texture's luminance, Rec. 709
  // weights, as the renders draw the scene under a heat map): a uniform in its shader, 0 or 1.
  function greyable(m) {
    const grey = { value: 0 };
    m.userData.grey = grey;
    m.onBeforeCompile = (shader) => {
      shader.uniforms.regardGrey = grey;
      shader.fragmentShader = 'uniform float regardGrey;\n' + shader.fragmentShader.replace(
        '#include <map_fragment>',
        '#include <map_fragment>\n\tdiffuseColor.rgb = mix(diffuseColor.rgb, vec3(dot(diffuseColor.rgb, vec3(0.2126, 0.7152, 0.0722))), regardGrey);');
    };
    m.customProgramCacheKey = () => 'regard-grey';
  }

  // With the heat map on, the surfaces are in grey and dimmed to 15 % so that the attention (an
  // emissive layer: light added where people looked) reads against them, not against the products'
  // own colours; off, everything as in the file.
  function applyHeat(root, on) {
    root.traverse((o) => {
      if (!o.isMesh) return;
      for (const m of Array.isArray(o.material) ? o.material : [o.material]) {
        if (m.userData.grey) m.userData.grey.value = on ? 1 : 0;
        if (m.userData.baseColor) m.color.copy(m.userData.baseColor).multiplyScalar(on ? 0.15 : 1);
        if (!m.userData.heatMap) continue;
        m.emissiveMap = on ? m.userData.heatMap : null;
        if (m.emissive) m.emissive.copy(on ? m.userData.heatColor : new THREE.Color(0, 0, 0));
        m.needsUpdate = true;
      }
    });
  }

  const carriesHeat = (o) => o.isMesh && (Array.isArray(o.material) ? o.material : [o.material]).some((m) => m.userData.heatMap);

  // Whether the heat-carrying surfaces face the centre of their box — a 360° video sphere, to be
  // seen from within — judged on up to ~200 vertices of each.
  function facesInward(root, centre) {
    let inward = 0, outward = 0;
    const p = new THREE.Vector3(), n = new THREE.Vector3(), normalMatrix = new THREE.Matrix3();
    root.updateWorldMatrix(true, true);
    root.traverse((o) => {
      const pos = o.geometry && o.geometry.attributes.position, nor = o.geometry && o.geometry.attributes.normal;
      if (!carriesHeat(o) || !pos || !nor) return;
      normalMatrix.getNormalMatrix(o.matrixWorld);
      for (let i = 0; i < pos.count; i += Math.max(1, Math.floor(pos.count / 200))) {
        p.fromBufferAttribute(pos, i).applyMatrix4(o.matrixWorld);
        n.fromBufferAttribute(nor, i).applyMatrix3(normalMatrix);
        if (n.dot(centre.clone().sub(p)) > 0) inward++;
        else outward++;
      }
    });
    return inward > 3 * outward;
  }

  // The camera frames the objects that carry a heat map (the study's targets), or everything; inside
  // a video sphere it stands at the centre and looks around (drag), toward −z first.
  function frame(root) {
    const box = new THREE.Box3();
    root.traverse((o) => {
      if (carriesHeat(o)) box.expandByObject(o);
    });
    if (box.isEmpty()) box.setFromObject(root);
    const size = box.getSize(new THREE.Vector3()), centre = box.getCenter(new THREE.Vector3());
    const radius = Math.max(size.length() / 2, 0.05);
    api.inside = facesInward(root, centre);
    if (api.inside) {
      camera.position.copy(centre);
      camera.near = radius / 1000;
      camera.far = radius * 4;
      camera.updateProjectionMatrix();
      controls.target.copy(centre).add(new THREE.Vector3(0, 0, -radius / 1000));
      controls.enableZoom = false;
      controls.enablePan = false;
      controls.rotateSpeed = -0.4;  // drag the picture, as 360° players do
      controls.update();
      const hint = document.getElementById('controls-hint');
      if (hint) hint.textContent = 'Inside the video sphere: drag to look around.';
      return;
    }
    const distance = radius / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2));
    // From the front (+z, where viewers of a shelf stand), a little above.
    camera.position.copy(centre).add(new THREE.Vector3(0, 0.25, 1).normalize().multiplyScalar(distance * 0.75));
    camera.near = distance / 1000;
    camera.far = distance * 10;
    camera.updateProjectionMatrix();
    controls.target.copy(centre);
    controls.update();
  }

  const views = config.views;
  const statsOf = Object.fromEntries(views.map((v) => [v.key, v.stats || {}]));
  const select = document.getElementById('view');
  const groups = {};
  for (const v of views) {
    const label = { subgroup: 'Subgroups (mean per viewer)', difference: 'Differences', participant: 'Participants' }[v.kind] || v.kind;
    if (!groups[label]) {
      groups[label] = document.createElement('optgroup');
      groups[label].label = label;
      select.appendChild(groups[label]);
    }
    const o = document.createElement('option');
    o.value = v.key;
    o.textContent = v.label;
    groups[label].appendChild(o);
  }
  const heatBox = document.getElementById('heat');

  function legend(view) {
    const stops = view.signed ? config.diverging : config.colormap;
    const bar = document.getElementById('legend-bar');
    bar.style.background = 'linear-gradient(to right, ' + stops.join(', ') + ')';
    document.getElementById('legend-low').textContent = view.signed ? '−' + format(view.top, 4) : '0';
    document.getElementById('legend-high').textContent = (view.signed ? '+' : '') + format(view.top, 4) + ' ' + view.units_short;
    document.getElementById('legend-units').textContent = view.units;
    document.getElementById('legend').hidden = !api.heat;
  }

  async function setView(key) {
    const view = views.find((v) => v.key === key);
    if (!view) throw new Error('no view ' + key);
    api.state = 'loading';
    const root = await load(view);
    if (content) scene.remove(content);
    content = root;
    scene.add(root);
    applyHeat(root, api.heat);
    if (!framed) frame(root), (framed = true);
    api.view = key;
    select.value = key;
    legend(view);
    document.getElementById('info').innerHTML = '<p class="hint">Click an object for its figures.</p>';
    draw();
    loading(null);
    api.state = 'ready';
  }
  function setHeat(on) {
    api.heat = !!on;
    heatBox.checked = api.heat;
    if (content) applyHeat(content, api.heat);
    const view = views.find((v) => v.key === api.view);
    if (view) legend(view);
    draw();
  }

  // The figures of the object under the pointer.
  function objectAt(x, y) {
    if (!content) return null;
    const rect = canvas.getBoundingClientRect();
    const p = new THREE.Vector2(((x - rect.left) / rect.width) * 2 - 1, -((y - rect.top) / rect.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(p, camera);
    const hit = ray.intersectObject(content, true)[0];
    if (!hit) return null;
    const stats = statsOf[api.view] || {};
    for (let o = hit.object; o; o = o.parent) if (o.name && stats[o.name]) return o.name;
    for (let o = hit.object; o; o = o.parent) if (o.name) return o.name;
    return null;
  }
  function showObject(name) {
    const view = views.find((v) => v.key === api.view);
    const info = document.getElementById('info');
    if (!name) {
      info.innerHTML = '<p class="hint">Nothing there; click an object.</p>';
      return;
    }
    const rows = [];
    for (const key of view.stats_from || [api.view]) {
      const s = (statsOf[key] || {})[name];
      const who = views.find((v) => v.key === key);
      const title = (view.stats_from || []).length > 1 ? '<tr><th colspan="2">' + escapeHtml(who ? who.label : key) + '</th></tr>' : '';
      if (!s) {
        rows.push(title + '<tr><td colspan="2">not looked at</td></tr>');
        continue;
      }
      rows.push(title + s.map(([k, v, digits, unit]) => '<tr><td>' + escapeHtml(k) + '</td><td class="num">' + format(v, digits) + (unit ? ' ' + escapeHtml(unit) : '') + '</td></tr>').join(''));
    }
    info.innerHTML = '<h3 id="info-name">' + escapeHtml(name) + '</h3><table>' + rows.join('') + '</table>';
  }
  let down = null;
  canvas.addEventListener('pointerdown', (e) => (down = [e.clientX, e.clientY]));
  canvas.addEventListener('pointerup', (e) => {
    if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4) return;
    showObject(objectAt(e.clientX, e.clientY));
  });

  api.setView = (key) => setView(key).catch((e) => fail(e.message));
  api.setHeat = setHeat;
  api.screenOf = (name) => {
    if (!content) return null;
    const o = content.getObjectByName(name);
    if (!o) return null;
    const c = new THREE.Box3().setFromObject(o).getCenter(new THREE.Vector3()).project(camera);
    const rect = canvas.getBoundingClientRect();
    return { x: rect.left + ((c.x + 1) / 2) * rect.width, y: rect.top + ((1 - c.y) / 2) * rect.height };
  };
  select.addEventListener('change', () => api.setView(select.value));
  heatBox.addEventListener('change', () => setHeat(heatBox.checked));
  const initial = views.find((v) => v.key === config.initial) ? config.initial : views[0] && views[0].key;
  if (!initial) return fail('This study has no heat-mapped scenes to show.');
  api.setView(initial);
}
