// The browser viewer of a runup run (served from the run folder: view/ beside surface/).
// URL parameters: frame=K (the slider stepped to snapshot K), view=top (an orthographic plan of the
// tank, north up, the frustum the tank's plan widened to the window's aspect), bare=1 (no
// controls drawn: for screenshots), w=PX&h=PX (the canvas's size, default the window's). When
// the frame is on screen, document.title ends "ready".
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { PointerLockControls } from 'three/addons/controls/PointerLockControls.js';
import { VRButton } from 'three/addons/webxr/VRButton.js';

const params = new URLSearchParams(location.search);
if (params.get('bare') === '1') document.body.classList.add('bare');
const index = await (await fetch('../surface/surfaces.json')).json();
const frames = index.snapshots;
const lo = index.bounds.lo, hi = index.bounds.hi;
// glTF is y up: a run's (x, y, z) is (x, z, −y) here.
const centre = new THREE.Vector3((lo[0] + hi[0]) / 2, (lo[2] + hi[2]) / 2, -(lo[1] + hi[1]) / 2);
const span = Math.max(hi[0] - lo[0], hi[1] - lo[1]);

const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
const fixed = [Number(params.get('w')), Number(params.get('h'))];
const size = () => (fixed[0] > 0 && fixed[1] > 0 ? fixed : [window.innerWidth, window.innerHeight]);
renderer.setSize(...size());
renderer.xr.enabled = true;
document.body.appendChild(renderer.domElement);
// WebXR where the browser has an immersive headset (the button says so otherwise, so none is shown).
if (navigator.xr && (await navigator.xr.isSessionSupported('immersive-vr').catch(() => false))) {
  document.body.appendChild(VRButton.createButton(renderer));
}

const scene = new THREE.Scene();
scene.background = new THREE.Color(0xffffff);
scene.add(new THREE.HemisphereLight(0xffffff, 0x667755, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.2);
sun.position.set(centre.x + span, centre.y + 2 * span, centre.z + span);
scene.add(sun);

const top = params.get('view') === 'top';
let camera;
if (top) {
  const a = size()[0] / size()[1];
  let w = hi[0] - lo[0], h = hi[1] - lo[1];
  if (w / h < a) w = h * a; else h = w / a;
  camera = new THREE.OrthographicCamera(-w / 2, w / 2, h / 2, -h / 2, 0.001, 100 * span + 1000);
  camera.position.set(centre.x, hi[2] + 10 * span, centre.z);
  camera.up.set(0, 0, -1);
  camera.lookAt(centre.x, 0, centre.z);
} else {
  camera = new THREE.PerspectiveCamera(50, size()[0] / size()[1], span / 1e4, span * 20);
  camera.position.set(centre.x - 0.1 * span, centre.y + 0.3 * span, centre.z + 0.55 * span);
}
window.addEventListener('resize', () => {
  if (top) return;
  renderer.setSize(...size());
  camera.aspect = size()[0] / size()[1];
  camera.updateProjectionMatrix();
});
const orbit = top ? null : new OrbitControls(camera, renderer.domElement);
if (orbit) { orbit.target.copy(centre); orbit.update(); }

// Depth colours: light cyan at 0 to deep blue at the run's deepest, as the legend shows.
const dmax = Math.max(index.depth_max_m, 1e-6);
const shallow = new THREE.Color(0.55, 0.85, 1.0), deep = new THREE.Color(0.02, 0.12, 0.55);
function depthColour(d) { return shallow.clone().lerp(deep, Math.min(Math.max(d / dmax, 0), 1)); }
const ramp = document.getElementById('ramp').getContext('2d');
for (let i = 0; i < 160; i++) { ramp.fillStyle = '#' + depthColour(dmax * i / 159).getHexString(); ramp.fillRect(i, 0, 1, 14); }
document.getElementById('ticks').textContent = `0 … ${dmax.toPrecision(3)}`;

const loader = new GLTFLoader();
const load = (url) => new Promise((ok, fail) => loader.load(url, ok, undefined, fail));
let ground = null;
const town = await load('../surface/' + index.town);
town.scene.traverse((o) => {
  if (o.isMesh) {
    o.material = new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide });
    if (o.name === 'terrain') ground = o;
  }
});
scene.add(town.scene);

const cache = new Map();
let shown = null, current = 0;
async function water(k) {
  if (!cache.has(k)) {
    const g = await load('../surface/' + frames[k].glb);
    g.scene.traverse((o) => {
      if (!o.isMesh) return;
      const d = o.geometry.getAttribute('_depth');
      const c = new Float32Array(3 * d.count);
      for (let i = 0; i < d.count; i++) { const col = depthColour(d.getX(i)); c.set([col.r, col.g, col.b], 3 * i); }
      o.geometry.setAttribute('color', new THREE.BufferAttribute(c, 3));
      o.material = new THREE.MeshLambertMaterial({ vertexColors: true, transparent: !top, opacity: top ? 1 : 0.85 });
    });
    cache.set(k, g.scene);
  }
  return cache.get(k);
}
const slider = document.getElementById('slider');
slider.max = String(Math.max(frames.length - 1, 0));
async function show(k) {
  current = k;
  const w = await water(k);
  if (k !== current) return;
  if (shown) scene.remove(shown);
  scene.add(w);
  shown = w;
  slider.value = String(k);
  document.getElementById('time').textContent = `t = ${frames[k].time_s.toFixed(2)} s`;
}
let pending = Promise.resolve();
slider.addEventListener('input', () => { pending = show(Number(slider.value)); });
let playing = false;
const play = document.getElementById('play');
play.addEventListener('click', () => { playing = !playing; play.textContent = playing ? 'Pause' : 'Play'; });
setInterval(() => { if (playing && frames.length) show((current + 1) % frames.length); }, 500);

// Walk mode: eye height over the terrain, W A S D at about 1.4 m/s full scale.
const walker = new PointerLockControls(camera, renderer.domElement);
const keys = new Set();
document.addEventListener('keydown', (e) => keys.add(e.code));
document.addEventListener('keyup', (e) => keys.delete(e.code));
document.getElementById('walk').addEventListener('click', () => {
  if (orbit) orbit.enabled = false;
  camera.position.set(centre.x, centre.y, centre.z);
  walker.lock();
});
walker.addEventListener('unlock', () => { if (orbit) orbit.enabled = true; });
const down = new THREE.Raycaster();
const clock = new THREE.Clock();
renderer.setAnimationLoop(() => {
  const dt = clock.getDelta();
  if (walker.isLocked) {
    const v = 0.8 * index.eye_height_m * dt;
    if (keys.has('KeyW')) walker.moveForward(v);
    if (keys.has('KeyS')) walker.moveForward(-v);
    if (keys.has('KeyD')) walker.moveRight(v);
    if (keys.has('KeyA')) walker.moveRight(-v);
    down.set(new THREE.Vector3(camera.position.x, hi[2] + span, camera.position.z), new THREE.Vector3(0, -1, 0));
    const hit = ground ? down.intersectObject(ground)[0] : null;
    camera.position.y = (hit ? hit.point.y : lo[2]) + index.eye_height_m;
  }
  renderer.render(scene, camera);
});
// The first frame, then the slider stepped to `frame` as a hand would (its input events).
await show(0);
const start = Math.min(Number(params.get('frame') || 0), Math.max(frames.length - 1, 0));
for (let k = 1; k <= start; k++) {
  slider.value = String(k);
  slider.dispatchEvent(new Event('input'));
}
await pending;
requestAnimationFrame(() => requestAnimationFrame(() => {
  document.body.dataset.canvas = `${renderer.domElement.clientWidth}x${renderer.domElement.clientHeight}`;
  document.title += ' ready';
}));
