// The 3-D scene of the serpentail web viewer, drawn with three.js, rendered on demand.
//
// Metres, the base frame of docs/model.md (z along the straight tail, x up). Every
// object is created once per design; an update only writes the instance matrices and
// colours of a few InstancedMesh objects, and renders one frame (no animation loop).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

export const COLORS = {
  slack: [150, 150, 150], ghost: [185, 200, 225], link: [60, 60, 60],
  disk: [200, 205, 215], base: [110, 110, 120], joint: [120, 120, 120],
  stop: [230, 30, 30], com: [255, 140, 0], force: [220, 40, 40], moment: [40, 90, 220],
  target: [20, 170, 80], nearest: [200, 30, 200], mount: [150, 150, 165],
};

const Y = new THREE.Vector3(0, 1, 0);
const _p = new THREE.Vector3(), _q = new THREE.Vector3(), _d = new THREE.Vector3();
const _m = new THREE.Matrix4(), _quat = new THREE.Quaternion(), _s = new THREE.Vector3();
const _c = new THREE.Color();

function rgb(c) { return _c.setRGB(c[0] / 255, c[1] / 255, c[2] / 255, THREE.SRGBColorSpace); }

// Cylinders from point to point, one instanced mesh (cables, links, dashes, the ghost).
class Segments {
  constructor(scene, capacity, radius, material) {
    const geometry = new THREE.CylinderGeometry(1, 1, 1, 8, 1, false);
    this.mesh = new THREE.InstancedMesh(geometry, material, capacity);
    this.mesh.count = 0;
    this.mesh.frustumCulled = false;
    this.radius = radius;
    this.capacity = capacity;
    scene.add(this.mesh);
  }
  // segments: [[p, q, rgb], ...] with p, q arrays of 3 numbers [m]
  set(segments) {
    let k = 0;
    for (const [p, q, color] of segments) {
      if (k >= this.capacity) break;
      _p.fromArray(p); _q.fromArray(q);
      _d.subVectors(_q, _p);
      const length = _d.length();
      if (length <= 0) continue;
      _quat.setFromUnitVectors(Y, _d.divideScalar(length));
      _s.set(this.radius, length, this.radius);
      _m.compose(_p.add(_q).multiplyScalar(0.5), _quat, _s);
      this.mesh.setMatrixAt(k, _m);
      this.mesh.setColorAt(k, rgb(color));
      k += 1;
    }
    this.mesh.count = k;
    this.mesh.instanceMatrix.needsUpdate = true;
    if (this.mesh.instanceColor) this.mesh.instanceColor.needsUpdate = true;
  }
}

function polylineSegments(points, color) {
  const out = [];
  for (let i = 0; i + 1 < points.length; i++) out.push([points[i], points[i + 1], color]);
  return out;
}

function dashSegments(points, dash, gap, color) {
  const out = [];
  for (let i = 0; i + 1 < points.length; i++) {
    const p = points[i], q = points[i + 1];
    const d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
    const length = Math.hypot(d[0], d[1], d[2]);
    for (let s = 0; s < length; s += dash + gap) {
      const e = Math.min(s + dash, length);
      out.push([p.map((v, j) => v + d[j] * s / length), p.map((v, j) => v + d[j] * e / length), color]);
    }
  }
  return out;
}

class Arrow {
  constructor(scene, color, radius) {
    const material = new THREE.MeshLambertMaterial({ color: rgb(color).clone() });
    this.group = new THREE.Group();
    this.shaft = new THREE.Mesh(new THREE.CylinderGeometry(1, 1, 1, 12), material);
    this.head = new THREE.Mesh(new THREE.ConeGeometry(1, 1, 16), material);
    this.group.add(this.shaft, this.head);
    this.radius = radius;
    scene.add(this.group);
  }
  set(vec) {
    _d.fromArray(vec);
    const length = _d.length();
    this.group.visible = length > 1e-9;
    if (!this.group.visible) return;
    const head = Math.min(3 * this.radius * 2, 0.4 * length);
    this.group.quaternion.setFromUnitVectors(Y, _d.divideScalar(length));
    this.shaft.scale.set(this.radius, length - head, this.radius);
    this.shaft.position.set(0, (length - head) / 2, 0);
    this.head.scale.set(this.radius * 2.4, head, this.radius * 2.4);
    this.head.position.set(0, length - head / 2, 0);
  }
}

export class TailView {
  // canvas: an HTMLCanvasElement; labels: an element over it for the text labels;
  // design: /api/state's "design" object; options: {antialias, alpha, desynchronized,
  // preserveDrawingBuffer, powerPreference} (WebGL context attributes) and pixelRatio
  constructor(canvas, labels, design, options = {}) {
    this.canvas = canvas;
    this.labelLayer = labels;
    this.renderer = new THREE.WebGLRenderer({
      canvas,
      antialias: options.antialias ?? true,
      alpha: options.alpha ?? false,
      desynchronized: options.desynchronized ?? false,
      preserveDrawingBuffer: options.preserveDrawingBuffer ?? false,
      powerPreference: options.powerPreference ?? 'high-performance',
    });
    this.renderer.setPixelRatio(options.pixelRatio ?? Math.min(window.devicePixelRatio, 2));
    this.renderer.setClearColor(0xf4f5f7);
    this.camera = new THREE.PerspectiveCamera(75, 1, 0.001, 100);
    this.camera.up.set(1, 0, 0);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.addEventListener('change', () => this.requestRender());
    this.pending = false;
    this.onRender = null;
    new ResizeObserver(() => this.resize()).observe(canvas);
    this.build(design);
  }

  build(design) {
    this.design = design;
    const L = design.length_m;
    const scene = new THREE.Scene();
    this.scene = scene;
    scene.add(new THREE.AmbientLight(0xffffff, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 2.0);
    sun.position.set(1, -1, 0.5);
    scene.add(sun);
    const grid = new THREE.GridHelper(1.6 * L, 16, 0x999999, 0xcccccc);
    grid.rotation.z = Math.PI / 2;  // the yz plane (normal x, the up direction)
    grid.position.set(-0.9 * L, 0, 0.5 * L);
    scene.add(grid);
    const r = 1.3 * design.disk_radius_m;
    const mount = new THREE.Mesh(
      new THREE.BoxGeometry(2 * r, 2 * r, 0.3 * r),
      new THREE.MeshLambertMaterial({ color: rgb(COLORS.mount).clone(), transparent: true, opacity: 0.6 }));
    mount.position.set(0, 0, -0.2 * r);
    scene.add(mount);
    const lambert = () => new THREE.MeshLambertMaterial({ color: 0xffffff });
    const nDisks = 64, nSub = 64;  // capacities (grown on demand by rebuild)
    const diskGeometry = new THREE.CylinderGeometry(design.disk_radius_m, design.disk_radius_m,
      design.disk_thickness_m, 32);
    diskGeometry.rotateX(Math.PI / 2);  // axis along local z
    this.disks = new THREE.InstancedMesh(diskGeometry, lambert(), nDisks);
    this.disks.count = 0;
    this.disks.frustumCulled = false;
    scene.add(this.disks);
    const sphere = new THREE.IcosahedronGeometry(design.sphere_radius_m, 1);
    this.joints = new THREE.InstancedMesh(sphere, lambert(), nSub);
    this.joints.count = 0;
    this.joints.frustumCulled = false;
    scene.add(this.joints);
    const line = design.line_m;
    this.links = new Segments(scene, 2 * nSub + 2, 2.5 * line / 2, lambert());
    this.cables = new Segments(scene, 4096, line / 2, lambert());
    this.ghost = new Segments(scene, 2 * nSub + 2, line,
      new THREE.MeshBasicMaterial({ color: 0xffffff, transparent: true, opacity: 0.55, depthWrite: false }));
    this.com = new THREE.Mesh(sphere, new THREE.MeshLambertMaterial({ color: rgb(COLORS.com).clone() }));
    this.com.scale.setScalar(1.6);
    scene.add(this.com);
    const shaft = 0.3 * design.disk_radius_m / 2;
    this.force = new Arrow(scene, COLORS.force, shaft);
    this.moment = new Arrow(scene, COLORS.moment, shaft);
    this.target = new THREE.Mesh(sphere, new THREE.MeshLambertMaterial({ color: rgb(COLORS.target).clone() }));
    this.nearest = new THREE.Mesh(sphere, new THREE.MeshLambertMaterial({ color: rgb(COLORS.nearest).clone() }));
    this.target.scale.setScalar(1.4);
    this.nearest.scale.setScalar(1.4);
    this.target.visible = this.nearest.visible = false;
    this.gap = new Segments(scene, 1, line / 2, lambert());
    scene.add(this.target, this.nearest);
    this.labels = {};
    this.labelLayer.replaceChildren();
    for (const name of ['com', 'force', 'moment', 'target', 'nearest']) {
      const el = document.createElement('div');
      el.className = 'label';
      el.style.display = 'none';
      this.labelLayer.appendChild(el);
      this.labels[name] = { el, pos: new THREE.Vector3(), visible: false };
    }
    this.setLabel('target', null, 'target');
    this.setLabel('nearest', null, 'nearest');
    this.camera.near = 0.01 * L;
    this.camera.far = 50 * L;
    this.resetView();
    this.resize();
  }

  // viser's view of the tail, moved towards the base so that the panel on the right
  // does not hide the mount and its arrows
  resetView() {
    const L = this.design.length_m;
    this.camera.up.set(1, 0, 0);
    this.camera.position.set(0.15 * L, -1.05 * L, 0.25 * L);
    this.controls.target.set(-0.1 * L, 0, 0.25 * L);
    this.controls.update();
    this.requestRender();
  }

  resize() {
    const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
    if (!w || !h) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  setLabel(name, position, text) {
    const label = this.labels[name];
    label.visible = position !== null;
    if (label.visible) label.pos.fromArray(position);
    if (text !== undefined) label.el.textContent = text;
  }

  // s: /api/command's "scene" object
  update(s) {
    const n = s.disk_center_m.length;
    for (let i = 0; i < n && i < this.disks.instanceMatrix.count; i++) {
      const c = s.disk_center_m[i], R = s.disk2base[i];
      _m.set(R[0][0], R[0][1], R[0][2], c[0], R[1][0], R[1][1], R[1][2], c[1],
        R[2][0], R[2][1], R[2][2], c[2], 0, 0, 0, 1);
      this.disks.setMatrixAt(i, _m);
      this.disks.setColorAt(i, rgb(i === 0 ? COLORS.base : COLORS.disk));
    }
    this.disks.count = n;
    this.disks.instanceMatrix.needsUpdate = true;
    this.disks.instanceColor.needsUpdate = true;
    const stops = new Set(s.stop_joints);
    s.joint_center_m.forEach((c, i) => {
      _m.makeTranslation(c[0], c[1], c[2]);
      this.joints.setMatrixAt(i, _m);
      this.joints.setColorAt(i, rgb(stops.has(i) ? COLORS.stop : COLORS.joint));
    });
    this.joints.count = s.joint_center_m.length;
    this.joints.instanceMatrix.needsUpdate = true;
    if (this.joints.instanceColor) this.joints.instanceColor.needsUpdate = true;
    this.links.set(polylineSegments(s.link_polyline_m, COLORS.link));
    const cable = [];
    for (const c of s.cables) {
      if (c.taut) cable.push(...polylineSegments(c.points_m, c.rgb));
      else cable.push(...dashSegments(c.points_m, this.design.dash_m, this.design.gap_m, COLORS.slack));
    }
    this.cables.set(cable);
    this.ghost.set(s.ghost_polyline_m ? polylineSegments(s.ghost_polyline_m, COLORS.ghost) : []);
    this.com.position.fromArray(s.com_m);
    this.setLabel('com', s.com_m, 'COM');
    this.force.set(s.force_arrow_m);
    this.moment.set(s.moment_arrow_m);
    this.setLabel('force', this.force.group.visible ? s.force_arrow_m : null, s.force_text);
    this.setLabel('moment', this.moment.group.visible ? s.moment_arrow_m : null, s.moment_text);
  }

  // target, nearest: arrays of 3 numbers [m], or null (hidden)
  setMarkers(target, nearest) {
    this.target.visible = target !== null;
    this.nearest.visible = nearest !== null;
    if (target) this.target.position.fromArray(target);
    if (nearest) this.nearest.position.fromArray(nearest);
    this.setLabel('target', target, 'target');
    this.setLabel('nearest', nearest, 'nearest');
    this.gap.set(target && nearest ? [[target, nearest, COLORS.nearest]] : []);
  }

  render() {
    this.renderer.render(this.scene, this.camera);
    const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
    for (const label of Object.values(this.labels)) {
      if (!label.visible) { label.el.style.display = 'none'; continue; }
      _p.copy(label.pos).project(this.camera);
      label.el.style.display = _p.z < 1 ? '' : 'none';
      label.el.style.transform =
        `translate(${((_p.x + 1) / 2 * w).toFixed(1)}px, ${((1 - _p.y) / 2 * h).toFixed(1)}px)`;
    }
    if (this.onRender) this.onRender();
  }

  requestRender() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => { this.pending = false; this.render(); });
  }
}
