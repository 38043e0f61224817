// The three.js scene of a race: sea, course, the fleet (instanced), trails, event markers and
// the wind arrow, updated for any time t by update(t).
import * as THREE from 'three';
import { enuToThree, orientationQuaternion, attitudeFromQuaternion, threeToEnu } from './orientation.js';
import { sampleBoat, sampleWind, boomAngle, sailKind } from './model.js';
import {
  BOAT, hullGeometry, rigGeometry, rudderGeometry, mainGeometry, jibGeometry, forestayAxis,
  buoyGeometry, roundingArrowGeometry, arrowGeometry, kiteGeometry,
} from './models.js';

const KITE_KINDS = ['asymmetric', 'symmetric', 'code0'];
const ZERO = new THREE.Matrix4().makeScale(0, 0, 0);

const DEG = Math.PI / 180;
const TRAIL_Y = 0.35;
const SEA = 0x1f5c85;
const MAX_TRAIL_SEGMENTS = 24000;

/** A text label that keeps its size on the screen (`height`: fraction of the view's height). */
export function label(text, color, height = 0.028) {
  const c = document.createElement('canvas');
  const ctx = c.getContext('2d');
  const font = 'bold 44px system-ui, sans-serif';
  ctx.font = font;
  const w = Math.ceil(ctx.measureText(text).width) + 24;
  c.width = w;
  c.height = 64;
  ctx.font = font;
  ctx.fillStyle = 'rgba(10, 25, 40, 0.6)';
  ctx.fillRect(0, 0, w, 64);
  ctx.fillStyle = color;
  ctx.textBaseline = 'middle';
  ctx.fillText(text, 12, 34);
  const tex = new THREE.CanvasTexture(c);
  tex.colorSpace = THREE.SRGBColorSpace;
  const s = new THREE.Sprite(new THREE.SpriteMaterial({ map: tex, depthWrite: false, sizeAttenuation: false }));
  // without size attenuation a sprite of height h covers h / (2 tan(fov / 2)) of the view
  const h = height * 2 * Math.tan((45 / 2) * DEG);
  s.scale.set((h * w) / 64, h, 1);
  s.center.set(0.5, 0);
  return s;
}

export class RaceScene {
  constructor(model, boatScale) {
    this.model = model;
    this.scene = new THREE.Scene();
    this.boatScale = boatScale;
    this.trailSeconds = Infinity;
    this.selected = -1;
    this._s = {};
    this._m = new THREE.Matrix4();
    this._m2 = new THREE.Matrix4();
    this._m3 = new THREE.Matrix4();
    this._q = new THREE.Quaternion();
    this._q2 = new THREE.Quaternion();
    this._p = new THREE.Vector3();
    this._v = new THREE.Vector3();
    this._sc = new THREE.Vector3();
    this.buildEnvironment();
    this.buildCourse();
    this.buildFleet();
    this.buildTrails();
    this.buildEvents();
  }

  buildEnvironment() {
    const { extent, center } = this.model;
    const scene = this.scene;
    scene.add(new THREE.HemisphereLight(0xeef6ff, 0x1d4060, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(0.4, 1, 0.3);
    scene.add(sun);
    const [cx, , cz] = enuToThree(center[0], center[1]);
    // The sea is the clear colour (no full-screen plane to shade: software WebGL stays fast);
    // a sky band far away gives the horizon.
    this.scene.background = new THREE.Color(SEA);
    const R = extent * 12;
    const sky = new THREE.Mesh(
      new THREE.CylinderGeometry(R, R, R * 0.6, 48, 1, true).translate(0, R * 0.3, 0),
      new THREE.MeshBasicMaterial({ color: 0xbfd7ea, side: THREE.BackSide, fog: false }),
    );
    sky.position.set(cx, 0, cz);
    scene.add(sky);
    const cell = extent > 4000 ? 500 : extent > 1500 ? 200 : 100;
    const n = Math.ceil((extent * 3) / cell / 2) * 2;
    const grid = new THREE.GridHelper(n * cell, n, 0x9fc3dd, 0x6f9dbf);
    grid.material.transparent = true;
    grid.material.opacity = 0.28;
    grid.material.depthWrite = false;
    grid.position.set(Math.round(cx / cell) * cell, 0.05, Math.round(cz / cell) * cell);
    scene.add(grid);
    this.gridCell = cell;

    // the wind: an arrow high over the course, pointing downwind
    this.windArrow = new THREE.Mesh(
      arrowGeometry(),
      new THREE.MeshLambertMaterial({ color: 0xf4f8ff, emissive: 0x334455 }),
    );
    // at the upwind edge of the course, high enough to clear the marks
    const L = extent * 0.1;
    const up = this.model.twdMedian * DEG;
    this.windArrow.scale.set(L, L, L);
    this.windArrow.position.set(cx + Math.sin(up) * extent * 0.6, extent * 0.04, cz - Math.cos(up) * extent * 0.6);
    this.windArrowCentre = this.windArrow.position.clone();
    this.windArrowLength = L;
    scene.add(this.windArrow);
  }

  buildCourse() {
    const { marks, lines, extent } = this.model;
    const s = this.boatScale * 1.0;
    const buoyH = Math.max(3, 3 * s);
    this.markObjects = [];
    const buoyGeo = buoyGeometry();
    const buoyMat = new THREE.MeshLambertMaterial({ color: 0xff8c1a });
    const portMat = new THREE.MeshLambertMaterial({ color: 0xd7263d, side: THREE.DoubleSide });
    const stbdMat = new THREE.MeshLambertMaterial({ color: 0x1b9e4b, side: THREE.DoubleSide });
    for (const m of marks) {
      const [x, , z] = enuToThree(m.x, m.y);
      const buoy = new THREE.Mesh(buoyGeo, buoyMat);
      buoy.scale.set(buoyH, buoyH, buoyH);
      buoy.position.set(x, 0, z);
      this.scene.add(buoy);
      const r = Math.max(12, 6 * s * 2.5);
      const arrow = new THREE.Mesh(roundingArrowGeometry(m.side, r), m.side === 'starboard' ? stbdMat : portMat);
      arrow.position.set(x, 0.3, z);
      this.scene.add(arrow);
      const lab = label(`${m.name} (${m.side === 'starboard' ? 'stbd' : 'port'})`, '#ffffff');
      lab.position.set(x, buoyH * 1.2, z);
      this.scene.add(lab);
      this.markObjects.push(buoy);
    }
    // laylines at the marks that ask for them, turned with the wind every frame
    this.laylines = [];
    const meta = this.model.meta;
    const unit = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(0, 0, 0), new THREE.Vector3(0, 0, -1)]);
    for (const m of marks) {
      const angle = m.laylines === 'upwind' ? Number(meta.tack_angle_deg) : m.laylines === 'downwind' ? Number(meta.gybe_angle_deg) : NaN;
      if (!(angle > 0)) continue;
      for (const tack of ['starboard', 'port']) {
        const line = new THREE.Line(unit, new THREE.LineDashedMaterial({
          color: tack === 'starboard' ? 0x3ddc84 : 0xff5a5f, dashSize: 0.015, gapSize: 0.01, transparent: true, opacity: 0.9,
        }));
        line.computeLineDistances();
        const [x, , z] = enuToThree(m.x, m.y);
        line.position.set(x, 0.6, z);
        line.scale.setScalar(extent * 0.7);
        this.scene.add(line);
        this.laylines.push({ line, mark: m.name, tack, kind: m.laylines, angle });
      }
    }
    const colors = { start: 0xffd23f, finish: 0xffffff, gate: 0xff8c1a };
    for (const l of lines) {
      const a = new THREE.Vector3(...enuToThree(l.x1, l.y1, 0.5));
      const b = new THREE.Vector3(...enuToThree(l.x2, l.y2, 0.5));
      const geo = new THREE.BufferGeometry().setFromPoints([a, b]);
      const len = a.distanceTo(b);
      const mat = new THREE.LineDashedMaterial({
        color: colors[l.kind] ?? 0xffffff, dashSize: Math.max(2, len / 30), gapSize: Math.max(1.5, len / 45),
      });
      const line = new THREE.Line(geo, mat);
      line.computeLineDistances();
      this.scene.add(line);
      for (const p of [a, b]) {
        const post = new THREE.Mesh(buoyGeo, new THREE.MeshLambertMaterial({ color: colors[l.kind] ?? 0xffffff }));
        post.scale.set(buoyH * 0.8, buoyH * 1.4, buoyH * 0.8);
        post.position.set(p.x, 0, p.z);
        this.scene.add(post);
      }
      const lab = label(l.name || l.kind, '#ffe680');
      lab.position.set((a.x + b.x) / 2, buoyH * 1.2, (a.z + b.z) / 2);
      this.scene.add(lab);
    }
  }

  buildFleet() {
    const n = this.model.boats.length;
    const mk = (geo, mat) => {
      const m = new THREE.InstancedMesh(geo, mat, Math.max(1, n));
      m.count = n;
      m.frustumCulled = false;
      m.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
      this.scene.add(m);
      return m;
    };
    this.hull = mk(hullGeometry(), new THREE.MeshLambertMaterial({ color: 0xffffff, side: THREE.DoubleSide }));
    this.rig = mk(rigGeometry(), new THREE.MeshLambertMaterial({ vertexColors: true }));
    this.rudder = mk(rudderGeometry(), new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide }));
    const sailMat = new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide });
    this.main = mk(mainGeometry(), sailMat);
    this.jib = mk(jibGeometry(), sailMat);
    this.kites = {};
    for (const k of KITE_KINDS) this.kites[k] = mk(kiteGeometry(k), sailMat);
    this._reef = new THREE.Matrix4();
    this._up = new THREE.Matrix4().makeTranslation(0, BOAT.boomY, 0);
    this._down = new THREE.Matrix4().makeTranslation(0, -BOAT.boomY, 0);
    const c = new THREE.Color();
    this.model.boats.forEach((b, i) => this.hull.setColorAt(i, c.set(b.color)));
    if (this.hull.instanceColor) this.hull.instanceColor.needsUpdate = true;
    this.jibAxis = forestayAxis();
    this.rudderOffset = new THREE.Matrix4().makeTranslation(0, BOAT.rudderY, BOAT.rudderZ);
    this.mainOffset = new THREE.Matrix4().makeTranslation(0, 0, BOAT.mastZ);
    this.jibOffset = new THREE.Matrix4().makeTranslation(...BOAT.forestayTack);

    this.ring = new THREE.Mesh(
      new THREE.RingGeometry(0.9, 1.05, 40).rotateX(-Math.PI / 2),
      new THREE.MeshBasicMaterial({ color: 0xffe14d, side: THREE.DoubleSide }),
    );
    this.ring.visible = false;
    this.scene.add(this.ring);
  }

  buildTrails() {
    // All tracks in one LineSegments, sorted by the start time of each segment: the draw range
    // covers what has been sailed so far, and the shader cuts each segment at the clock (and at
    // the tail length), so a trail ends exactly at its boat. One draw call, no uploads per frame.
    // Long races are thinned to at most MAX_TRAIL_SEGMENTS in all (a trail of every k-th sample
    // differs from the track by centimetres); the boats themselves use every sample.
    const total = this.model.boats.reduce((n, b) => n + Math.max(0, b.t.length - 1), 0);
    const every = Math.max(1, Math.ceil(total / MAX_TRAIL_SEGMENTS));
    const segs = [];
    for (const b of this.model.boats) {
      const n = b.t.length;
      for (let k = 0; k + 1 < n; k += every) {
        const k2 = Math.min(n - 1, k + every);
        if ([b.x[k], b.y[k], b.x[k2], b.y[k2]].every(Number.isFinite)) segs.push([b.t[k], b.index, k, k2]);
      }
    }
    segs.sort((p, q) => p[0] - q[0]);
    const N = segs.length;
    const pos = new Float32Array(6 * N);
    const col = new Float32Array(6 * N);
    const tt = new Float32Array(2 * N);
    this.segStart = new Float64Array(N);
    const c = new THREE.Color();
    let maxDur = 0;
    segs.forEach(([, bi, k, k2], j) => {
      const b = this.model.boats[bi];
      c.set(b.color);
      const rgb = c.getRGB(new THREE.Color(), THREE.SRGBColorSpace);
      [k, k2].forEach((kk, e) => {
        const [X, Y, Z] = enuToThree(b.x[kk], b.y[kk], TRAIL_Y);
        pos.set([X, Y, Z], 6 * j + 3 * e);
        col.set([rgb.r, rgb.g, rgb.b], 6 * j + 3 * e);
        tt[2 * j + e] = b.t[kk];
      });
      this.segStart[j] = b.t[k];
      maxDur = Math.max(maxDur, b.t[k2] - b.t[k]);
    });
    this.segMaxDur = maxDur;
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    g.setAttribute('aColor', new THREE.BufferAttribute(col, 3));
    g.setAttribute('aT', new THREE.BufferAttribute(tt, 1));
    this.trailMat = new THREE.ShaderMaterial({
      uniforms: { uT: { value: 0 }, uTail: { value: 1e9 } },
      vertexShader: `
        attribute vec3 aColor;
        attribute float aT;
        varying vec3 vColor;
        varying float vT;
        void main() {
          vColor = aColor;
          vT = aT;
          gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
        }`,
      fragmentShader: `
        uniform float uT;
        uniform float uTail;
        varying vec3 vColor;
        varying float vT;
        void main() {
          if (vT > uT || vT < uT - uTail) discard;
          gl_FragColor = vec4(vColor, 1.0);
        }`,
    });
    this.trails = new THREE.LineSegments(g, this.trailMat);
    this.trails.frustumCulled = false;
    this.scene.add(this.trails);
  }

  buildEvents() {
    const evs = this.model.events;
    const turns = evs.filter((e) => e.kind === 'tack' || e.kind === 'gybe');
    const others = evs.filter((e) => e.kind !== 'tack' && e.kind !== 'gybe');
    const L = this.model.boats.length ? this.model.boats[0].loa * this.boatScale : 10;
    const c = new THREE.Color();
    const s = {};
    const place = (list, geo, size, lift) => {
      const mesh = new THREE.InstancedMesh(geo, new THREE.MeshLambertMaterial({ color: 0xffffff }), Math.max(1, list.length));
      mesh.frustumCulled = false;
      const m = new THREE.Matrix4();
      list.forEach((e, i) => {
        sampleBoat(e.boat, e.t, s);
        const [x, , z] = enuToThree(s.x, s.y);
        m.makeScale(size, size, size).setPosition(x, lift, z);
        mesh.setMatrixAt(i, m);
        mesh.setColorAt(i, c.set(e.boat.color));
      });
      mesh.count = 0;
      this.scene.add(mesh);
      return { mesh, times: Float64Array.from(list, (e) => e.t) };
    };
    this.turnMarkers = place(turns, new THREE.OctahedronGeometry(1, 0), 0.1 * L, 0.15 * L);
    const pin = new THREE.ConeGeometry(0.5, 1.6, 6).rotateX(Math.PI).translate(0, 0.8, 0);
    this.otherMarkers = place(others, pin, 0.22 * L, 0.05 * L);
  }

  /** Live mode: the trails and the event markers drawn again from the model as it has grown. */
  rebuildTracks() {
    this.scene.remove(this.trails);
    this.trails.geometry.dispose();
    this.trailMat.dispose();
    this.buildTrails();
  }

  rebuildEvents() {
    for (const mk of [this.turnMarkers, this.otherMarkers]) {
      this.scene.remove(mk.mesh);
      mk.mesh.geometry.dispose();
      mk.mesh.material.dispose();
    }
    this.buildEvents();
  }

  /** Highlight boat i (ring and name label), or none (-1). */
  setSelected(i) {
    if (i === this.selected) return;
    this.selected = i;
    if (this.nameLabel) {
      this.scene.remove(this.nameLabel);
      this.nameLabel.material.map.dispose();
      this.nameLabel.material.dispose();
      this.nameLabel = null;
    }
    const b = this.model.boats[i];
    if (b) {
      this.nameLabel = label(b.name, b.color, 0.03);
      this.scene.add(this.nameLabel);
    }
  }

  setBoatScale(s) {
    this.boatScale = s;
  }

  /** Puts every object where it is at time t. */
  update(t) {
    const { boats } = this.model;
    const s = this._s;
    const m = this._m;
    const m2 = this._m2;
    const q = this._q;
    const p = this._p;
    const sc = this._sc;
    for (let i = 0; i < boats.length; i++) {
      const b = boats[i];
      sampleBoat(b, t, s);
      const qa = orientationQuaternion((Number.isFinite(s.heading) ? s.heading : 0) * DEG, (Number.isFinite(s.heel) ? s.heel : 0) * DEG);
      q.set(qa[0], qa[1], qa[2], qa[3]);
      const [X, Y, Z] = enuToThree(s.x, s.y, 0);
      p.set(X, Y, Z);
      const L = b.loa * this.boatScale;
      sc.set(L, L, L);
      m.compose(p, q, sc);
      this.hull.setMatrixAt(i, m);
      this.rig.setMatrixAt(i, m);
      const rud = Number.isFinite(s.rudder) ? s.rudder : 0;
      this._m3.makeRotationY(rud * DEG);
      m2.multiplyMatrices(m, this.rudderOffset).multiply(this._m3);
      this.rudder.setMatrixAt(i, m2);
      const boom = boomAngle(s);
      const lee = boom < 0 ? -1 : 1; // the side the sails set to
      // the main: swung to leeward, its belly to leeward and as deep as the trimmer's flattening leaves it,
      // as high as the reef leaves it (scaled about the boom)
      const flat = Number.isFinite(s.flat) ? Math.max(0.05, Math.min(1, s.flat)) : 1;
      const reef = Number.isFinite(s.reef) ? Math.max(0.2, Math.min(1, s.reef)) : 1;
      this._m3.makeRotationY(boom * DEG);
      this._reef.makeScale(lee * flat, reef, 1).premultiply(this._up).multiply(this._down);
      m2.multiplyMatrices(m, this.mainOffset).multiply(this._m3).multiply(this._reef);
      this.main.setMatrixAt(i, m2);
      const kind = sailKind(b, s.set);
      if (kind === 'jib') {
        const jib = Math.sign(boom) * Math.min(60, Math.abs(boom) * 0.85);
        this._m3.makeRotationAxis(this.jibAxis, jib * DEG);
        m2.multiplyMatrices(m, this.jibOffset).multiply(this._m3);
        this.jib.setMatrixAt(i, m2);
      } else {
        this.jib.setMatrixAt(i, ZERO);
      }
      for (const k of KITE_KINDS) {
        if (k === kind) {
          this._m3.makeScale(lee, 1, 1);
          m2.multiplyMatrices(m, this._m3);
          this.kites[k].setMatrixAt(i, m2);
        } else {
          this.kites[k].setMatrixAt(i, ZERO);
        }
      }
      if (i === this.selected) {
        this.ring.visible = true;
        this.ring.position.set(X, 0.4, Z);
        this.ring.scale.set(L * 0.75, 1, L * 0.75);
        if (this.nameLabel) this.nameLabel.position.set(X, L * 1.1, Z);
      }
    }
    if (this.selected < 0) this.ring.visible = false;
    for (const mesh of [this.hull, this.rig, this.rudder, this.main, this.jib, ...Object.values(this.kites)]) {
      mesh.instanceMatrix.needsUpdate = true;
    }

    // trails: draw range from the tail start to the clock; the shader trims inside segments
    const tail = this.trailSeconds;
    this.trailMat.uniforms.uT.value = t;
    this.trailMat.uniforms.uTail.value = Number.isFinite(tail) ? tail : 1e9;
    const hi = upperBound(this.segStart, t);
    const lo = Number.isFinite(tail) ? upperBound(this.segStart, t - tail - this.segMaxDur - 1e-6) : 0;
    this.trails.geometry.setDrawRange(2 * lo, 2 * Math.max(0, hi - lo));

    for (const mk of [this.turnMarkers, this.otherMarkers]) mk.mesh.count = upperBound(mk.times, t);

    const w = sampleWind(this.model.wind, t);
    for (const l of this.laylines) {
      // the side a boat approaches from: the reverse of its close-hauled (or running) heading
      l.line.visible = Number.isFinite(w.twd);
      const sgn = l.tack === 'starboard' ? 1 : -1;
      const bearing = l.kind === 'upwind' ? w.twd + 180 - sgn * l.angle / 2 : w.twd + sgn * l.angle / 2;
      l.line.rotation.set(0, -bearing * DEG, 0);
    }
    this.windArrow.visible = Number.isFinite(w.twd);
    if (this.windArrow.visible) {
      // the arrow's middle stays put; it points downwind
      const a = (w.twd + 180) * DEG;
      this.windArrow.rotation.set(0, -a, 0);
      this.windArrow.position.set(
        this.windArrowCentre.x - 0.5 * this.windArrowLength * Math.sin(a),
        this.windArrowCentre.y,
        this.windArrowCentre.z + 0.5 * this.windArrowLength * Math.cos(a),
      );
    }
    return w;
  }

  /** The laylines as drawn: where they start and their bearing, from their transforms. */
  drawnLaylines() {
    const d = new THREE.Vector3();
    return this.laylines.map((l) => {
      l.line.updateMatrixWorld();
      d.set(0, 0, -1).transformDirection(l.line.matrixWorld);
      const [x, y] = threeToEnu(l.line.position.x, l.line.position.y, l.line.position.z);
      let bearing = Math.atan2(d.x, -d.z) / DEG;
      if (bearing < 0) bearing += 360;
      return { mark: l.mark, tack: l.tack, kind: l.kind, x, y, bearing_deg: bearing, visible: l.line.visible };
    });
  }

  /** The drawn state of each boat, read back from the instance transforms (for tests). */
  drawnBoats() {
    const out = [];
    const m = new THREE.Matrix4();
    const inv = new THREE.Matrix4();
    const rel = new THREE.Matrix4();
    const p = new THREE.Vector3();
    const q = new THREE.Quaternion();
    const s = new THREE.Vector3();
    const d = new THREE.Vector3();
    const m2 = new THREE.Matrix4();
    const angleOf = (mesh, i) => {
      mesh.getMatrixAt(i, rel);
      rel.premultiply(inv);
      d.set(0, 0, 1).transformDirection(rel); // the part's aft direction in the boat's frame
      return Math.atan2(d.x, d.z) / DEG;
    };
    this.model.boats.forEach((b, i) => {
      this.hull.getMatrixAt(i, m);
      m.decompose(p, q, s);
      inv.copy(m).invert();
      const [x, y, z] = threeToEnu(p.x, p.y, p.z);
      const att = attitudeFromQuaternion([q.x, q.y, q.z, q.w]);
      const boom = angleOf(this.main, i);
      this.main.getMatrixAt(i, rel);
      rel.premultiply(inv);
      const ms = new THREE.Vector3();
      rel.decompose(new THREE.Vector3(), new THREE.Quaternion(), ms);
      this.jib.getMatrixAt(i, m2);
      let sail = m2.determinant() !== 0 ? 'jib' : null;
      for (const k of KITE_KINDS) {
        this.kites[k].getMatrixAt(i, m2);
        if (m2.determinant() !== 0) sail = k;
      }
      out.push({
        name: b.name,
        x, y, z,
        heading_deg: att.heading_deg,
        heel_deg: att.heel_deg,
        rudder_deg: angleOf(this.rudder, i),
        boom_deg: boom,
        length_m: s.x,
        sail, // the headsail drawn: "jib" or the kite's kind
        main_height: ms.y, // 1 full hoist, less when reefed
        main_camber: ms.x, // 1 the full belly, less when flattened
      });
    });
    return out;
  }
}

export function upperBound(a, v) {
  let lo = 0;
  let hi = a.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (a[mid] <= v) lo = mid + 1;
    else hi = mid;
  }
  return lo;
}
