// The report page's 3D replay viewer (bipedlab.report.replay inlines this after the three.js bundle).
//
// Each <div class="replay" data-replay="ID"> has a JSON header (script#ID-head) and its arrays,
// gzip-compressed and base64-encoded (script#ID-data). The viewer draws the model's geoms per body,
// moves the bodies frame by frame, and draws the overlays: CoM (and its ground projection), ZMP,
// support polygon, footprints, planned footsteps and contact forces. Time comes from the slider,
// from play, or from hovering a plotly chart whose x axis is time (window.bipedlabReplay.setTime).
(function () {
  "use strict";
  const FORCE_M_PER_N = 0.0015; // arrow length per newton [m/N]
  const GEOM = { PLANE: 0, SPHERE: 2, CAPSULE: 3, ELLIPSOID: 4, CYLINDER: 5, BOX: 6, MESH: 7 };
  const COLORS = { com: 0xd62728, zmp: 0x2ca02c, support: 0x1f77b4, prints: 0x7f7f7f, steps: 0xff7f0e, force: 0x9467bd };
  const registry = { viewers: [], setTime(t) { registry.viewers.forEach((v) => v.setTime(t)); } };
  window.bipedlabReplay = registry;

  async function decode(base64) {
    const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
    return new Response(stream).arrayBuffer();
  }

  function views(head, buffer) {
    const out = {};
    for (const [name, a] of Object.entries(head.arrays)) {
      const Type = a.dtype === "int32" ? Int32Array : Float32Array;
      out[name] = new Type(buffer, a.offset, a.length);
    }
    return out;
  }

  function material(rgba) {
    return new THREE.MeshStandardMaterial({
      color: new THREE.Color(rgba[0], rgba[1], rgba[2]), roughness: 0.75, metalness: 0.05,
      transparent: rgba[3] < 1, opacity: rgba[3],
    });
  }

  function geometry(type, s, k, a) {
    switch (type) {
      case GEOM.SPHERE: return new THREE.SphereGeometry(s[0], 20, 14);
      case GEOM.ELLIPSOID: return new THREE.SphereGeometry(1, 20, 14).scale(s[0], s[1], s[2]);
      case GEOM.CAPSULE: return new THREE.CapsuleGeometry(s[0], 2 * s[1], 6, 16).rotateX(Math.PI / 2);
      case GEOM.CYLINDER: return new THREE.CylinderGeometry(s[0], s[0], 2 * s[1], 20).rotateX(Math.PI / 2);
      case GEOM.BOX: return new THREE.BoxGeometry(2 * s[0], 2 * s[1], 2 * s[2]);
      case GEOM.MESH: {
        const m = a.geom_mesh[k], va = a.mesh_vertadr[m], vn = a.mesh_vertnum[m], fa = a.mesh_faceadr[m], fn = a.mesh_facenum[m];
        const g = new THREE.BufferGeometry();
        g.setAttribute("position", new THREE.BufferAttribute(a.mesh_vert.slice(3 * va, 3 * (va + vn)), 3));
        g.setIndex(new THREE.BufferAttribute(new Uint32Array(a.mesh_face.slice(3 * fa, 3 * (fa + fn))), 1));
        g.computeVertexNormals();
        return g;
      }
      default: return null;
    }
  }

  function floor(size, rgba) {
    const half = size[0] > 0 ? size[0] : 5;
    const group = new THREE.Group();
    const plane = new THREE.Mesh(new THREE.PlaneGeometry(2 * half, 2 * half), new THREE.MeshStandardMaterial({ color: 0xeef0f4, roughness: 1 }));
    plane.receiveShadow = true;
    group.add(plane);
    const grid = new THREE.GridHelper(2 * half, Math.round(20 * half), 0xb8bfcc, 0xd5dae3);
    grid.rotation.x = Math.PI / 2;
    grid.position.z = 1e-4;
    group.add(grid);
    return group;
  }

  class ReplayViewer {
    constructor(root, head, a) {
      this.root = root; this.head = head; this.a = a;
      this.n = head.frames; this.nbody = head.nbody; this.t = a.t; this.frame = -1;
      this.playing = false; this.speed = 1; this.needsRender = true; this.follow = true;
      this.followed = new THREE.Vector3(a.com ? a.com[0] : 0, a.com ? a.com[1] : 0, 0);
      const canvas = root.querySelector("canvas");
      this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
      this.renderer.setPixelRatio(window.devicePixelRatio || 1);
      this.scene = new THREE.Scene();
      this.scene.background = new THREE.Color(0xf7f8fb);
      this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 1.6));
      const sun = new THREE.DirectionalLight(0xffffff, 1.8);
      sun.position.set(2, -3, 5);
      this.scene.add(sun);
      this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 200);
      this.camera.up.set(0, 0, 1);
      this.controls = new THREE.OrbitControls(this.camera, canvas);
      this.controls.addEventListener("change", () => { this.needsRender = true; });
      this.buildBodies();
      this.buildGround();
      this.buildOverlays();
      this.bindControls();
      new ResizeObserver(() => this.resize()).observe(canvas.parentElement);
      this.resize();
      this.show(0);
      this.frameCamera();
      const loop = (now) => { this.tick(now); requestAnimationFrame(loop); };
      requestAnimationFrame(loop);
    }

    buildBodies() {
      const a = this.a, h = this.head;
      this.bodies = [];
      for (let b = 0; b < this.nbody; b++) {
        const g = new THREE.Group();
        this.scene.add(g);
        this.bodies.push(g);
      }
      for (let k = 0; k < h.ngeom; k++) {
        const type = a.geom_type[k], s = a.geom_size.subarray(3 * k, 3 * k + 3), rgba = a.geom_rgba.subarray(4 * k, 4 * k + 4);
        let obj;
        if (type === GEOM.PLANE) { obj = floor(s, rgba); obj.userData.floor = true; }
        else {
          const geo = geometry(type, s, k, a);
          if (!geo) continue;
          obj = new THREE.Mesh(geo, material(rgba));
        }
        if (type === GEOM.PLANE) this.hasFloor = true;
        const q = a.geom_quat.subarray(4 * k, 4 * k + 4);
        obj.position.set(a.geom_pos[3 * k], a.geom_pos[3 * k + 1], a.geom_pos[3 * k + 2]);
        obj.quaternion.set(q[1], q[2], q[3], q[0]);
        this.bodies[a.geom_body[k]].add(obj);
      }
    }

    buildGround() {
      // a model without a floor (a robot file alone) still gets the ground plane z = 0 as a grid
      if (this.hasFloor) return;
      const grid = new THREE.GridHelper(4, 40, 0xc5ccd8, 0xe1e5ec);
      grid.rotation.x = Math.PI / 2;
      this.scene.add(grid);
    }

    buildOverlays() {
      const a = this.a, h = this.head;
      const layer = (name) => { const g = new THREE.Group(); g.name = name; this.scene.add(g); return g; };
      this.overlays = {};
      const dot = (color, r) => new THREE.Mesh(new THREE.SphereGeometry(r, 16, 12), new THREE.MeshBasicMaterial({ color, depthTest: false }));
      if (a.com) {
        const g = layer("com");
        this.comDot = dot(COLORS.com, 0.015); this.comDot.renderOrder = 2;
        this.comFoot = dot(COLORS.com, 0.008);
        this.comLine = new THREE.Line(new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]),
          new THREE.LineDashedMaterial({ color: COLORS.com, dashSize: 0.02, gapSize: 0.015 }));
        g.add(this.comDot, this.comFoot, this.comLine);
        this.overlays.com = g;
      }
      if (a.zmp) {
        const g = layer("zmp");
        this.zmpDot = dot(COLORS.zmp, 0.012);
        g.add(this.zmpDot);
        this.overlays.zmp = g;
      }
      if (a.support) {
        const g = layer("support");
        const geo = new THREE.BufferGeometry();
        geo.setAttribute("position", new THREE.BufferAttribute(new Float32Array(3 * h.support_width), 3));
        this.supportLine = new THREE.LineLoop(geo, new THREE.LineBasicMaterial({ color: COLORS.support, depthTest: false }));
        this.supportLine.renderOrder = 2;
        g.add(this.supportLine);
        this.overlays.support = g;
      }
      const rectangles = (arr, color, name) => {
        const pts = [];
        for (let i = 0; i < arr.length / 12; i++) {
          for (let c = 0; c < 4; c++) {
            const p = 12 * i + 3 * c, q = 12 * i + 3 * ((c + 1) % 4);
            pts.push(new THREE.Vector3(arr[p], arr[p + 1], arr[p + 2] + 2e-3), new THREE.Vector3(arr[q], arr[q + 1], arr[q + 2] + 2e-3));
          }
        }
        const g = layer(name);
        g.add(new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(pts), new THREE.LineBasicMaterial({ color })));
        this.overlays[name] = g;
      };
      if (a.footprints && a.footprints.length) rectangles(a.footprints, COLORS.prints, "footprints");
      if (a.footsteps && a.footsteps.length) rectangles(a.footsteps, COLORS.steps, "footsteps");
      if (a.forces) {
        const g = layer("forces");
        this.arrows = [];
        for (let c = 0; c < h.contacts; c++) {
          const arrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.1, COLORS.force, 0.03, 0.02);
          [arrow.line, arrow.cone].forEach((o) => { o.material.depthTest = false; o.renderOrder = 3; });  // seen through the legs
          this.arrows.push(arrow);
          g.add(arrow);
        }
        this.overlays.forces = g;
      }
    }

    frameCamera() {
      // fit the robot as it stands in the shown frame (every geom but the floor) into the view
      const box = new THREE.Box3();
      this.scene.updateMatrixWorld(true);
      this.bodies.forEach((g) => g.children.forEach((obj) => { if (!obj.userData.floor) box.expandByObject(obj); }));
      if (box.isEmpty()) box.set(new THREE.Vector3(-0.5, -0.5, 0), new THREE.Vector3(0.5, 0.5, 1));
      const sphere = box.getBoundingSphere(new THREE.Sphere());
      const distance = (1.15 * sphere.radius) / Math.sin((this.camera.fov * Math.PI) / 360);
      this.controls.target.copy(sphere.center);
      if (this.a.com) this.followed.set(this.a.com[3 * this.frame], this.a.com[3 * this.frame + 1], 0);
      this.camera.position.copy(sphere.center).add(new THREE.Vector3(0.55, -0.75, 0.36).normalize().multiplyScalar(distance));
      this.controls.update();
      this.needsRender = true;
    }

    bindControls() {
      const r = this.root;
      this.slider = r.querySelector("input.replay-time");
      this.slider.max = String(this.n - 1);
      this.label = r.querySelector(".replay-clock");
      this.playButton = r.querySelector("button.replay-play");
      this.slider.addEventListener("input", () => { this.pause(); this.show(Number(this.slider.value)); this.markCharts(); });
      this.playButton.addEventListener("click", () => (this.playing ? this.pause() : this.play()));
      r.querySelector("select.replay-speed").addEventListener("change", (e) => { this.speed = Number(e.target.value); });
      r.querySelectorAll("input.replay-layer").forEach((box) => {
        const g = this.overlays[box.value];
        if (!g) { box.parentElement.classList.add("absent"); box.disabled = true; box.checked = false; return; }
        box.addEventListener("change", () => { g.visible = box.checked; this.needsRender = true; });
      });
      r.querySelector("button.replay-reset").addEventListener("click", () => this.frameCamera());
      const follow = r.querySelector("input.replay-follow");
      if (follow) follow.addEventListener("change", () => { this.follow = follow.checked; });
    }

    resize() {
      const c = this.renderer.domElement, w = c.parentElement.clientWidth, h = Math.max(320, Math.round(w * 0.5));
      this.renderer.setSize(w, h, true);
      this.camera.aspect = w / h;
      this.camera.updateProjectionMatrix();
      this.needsRender = true;
    }

    indexAt(time) {
      const t = this.t;
      let lo = 0, hi = this.n - 1;
      if (time <= t[0]) return 0;
      if (time >= t[hi]) return hi;
      while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (t[mid] <= time) lo = mid; else hi = mid; }
      return time - t[lo] < t[hi] - time ? lo : hi;
    }

    setTime(time) { this.pause(); this.show(this.indexAt(time)); }

    play() {
      if (this.frame >= this.n - 1) this.show(0);
      this.playing = true; this.clock = this.t[this.frame]; this.last = null;
      this.playButton.textContent = "\u275a\u275a pause";
    }

    pause() {
      if (!this.playing) return;
      this.playing = false;
      this.playButton.textContent = "\u25b6 play";
      this.markCharts();
    }

    tick(now) {
      if (this.playing) {
        if (this.last !== null) this.clock += (this.speed * (now - this.last)) / 1000;
        this.last = now;
        const k = this.indexAt(this.clock);
        if (k !== this.frame) this.show(k);
        if (this.clock >= this.t[this.n - 1]) this.pause();
      }
      if (this.needsRender) { this.renderer.render(this.scene, this.camera); this.needsRender = false; }
    }

    show(k) {
      const a = this.a, nb = this.nbody;
      this.frame = k;
      for (let b = 0; b < nb; b++) {
        const p = 3 * (k * nb + b), q = 4 * (k * nb + b);
        this.bodies[b].position.set(a.body_pos[p], a.body_pos[p + 1], a.body_pos[p + 2]);
        this.bodies[b].quaternion.set(a.body_quat[q + 1], a.body_quat[q + 2], a.body_quat[q + 3], a.body_quat[q]);
      }
      if (this.comDot) {
        const x = a.com[3 * k], y = a.com[3 * k + 1], z = a.com[3 * k + 2];
        this.comDot.position.set(x, y, z);
        this.comFoot.position.set(x, y, 0);
        this.comLine.geometry.setFromPoints([new THREE.Vector3(x, y, z), new THREE.Vector3(x, y, 0)]);
        this.comLine.computeLineDistances();
      }
      if (this.zmpDot) {
        const x = a.zmp[3 * k], y = a.zmp[3 * k + 1];
        this.zmpDot.visible = Number.isFinite(x) && Number.isFinite(y);
        if (this.zmpDot.visible) this.zmpDot.position.set(x, y, a.zmp[3 * k + 2] + 3e-3);
      }
      if (this.supportLine) {
        const w = this.head.support_width, pos = this.supportLine.geometry.attributes.position;
        let count = 0;
        for (let i = 0; i < w; i++) {
          const x = a.support[2 * (k * w + i)], y = a.support[2 * (k * w + i) + 1];
          if (Number.isFinite(x)) { pos.setXYZ(count++, x, y, 3e-3); }
        }
        pos.needsUpdate = true;
        this.supportLine.geometry.setDrawRange(0, count);
      }
      if (this.arrows) {
        const c = this.head.contacts;
        this.arrows.forEach((arrow, i) => {
          const o = 3 * (k * c + i), f = new THREE.Vector3(a.forces[o], a.forces[o + 1], a.forces[o + 2]);
          const len = f.length();
          arrow.visible = Number.isFinite(len) && len > 0;
          if (!arrow.visible) return;
          arrow.position.set(a.force_points[o], a.force_points[o + 1], a.force_points[o + 2]);
          arrow.setDirection(f.normalize());
          arrow.setLength(Math.max(len * FORCE_M_PER_N, 0.01), 0.03, 0.02);
        });
      }
      if (this.follow && a.com) {  // the camera tracks the CoM over the ground (x, y), as MuJoCo's tracking camera
        const dx = a.com[3 * k] - this.followed.x, dy = a.com[3 * k + 1] - this.followed.y;
        this.controls.target.x += dx; this.controls.target.y += dy;
        this.camera.position.x += dx; this.camera.position.y += dy;
        this.followed.set(a.com[3 * k], a.com[3 * k + 1], 0);
        this.controls.update();
      }
      this.slider.value = String(k);
      this.label.textContent = `t = ${this.t[k].toFixed(2)} s / ${this.t[this.n - 1].toFixed(2)} s`;
      this.needsRender = true;
    }

    markCharts() {
      if (!window.Plotly) return;
      const x = this.t[this.frame];
      timeCharts().forEach((gd) => {
        window.Plotly.relayout(gd, { shapes: [{ type: "line", xref: "x", yref: "paper", x0: x, x1: x, y0: 0, y1: 1, line: { color: "#d62728", width: 1, dash: "dot" } }] });
      });
    }
  }

  function timeCharts() {
    return [...document.querySelectorAll(".plotly-graph-div")].filter((gd) => {
      const title = gd.layout && gd.layout.xaxis && gd.layout.xaxis.title;
      return title && (title.text || title) === "t [s]";
    });
  }

  function fail(root, message) {
    root.querySelector(".replay-stage").innerHTML = "";
    const p = document.createElement("p");
    p.className = "replay-error";
    p.textContent = message;
    root.querySelector(".replay-stage").appendChild(p);
    root.classList.add("failed");
  }

  async function start(root) {
    const id = root.dataset.replay;
    try {
      const head = JSON.parse(document.getElementById(`${id}-head`).textContent);
      const a = views(head, await decode(document.getElementById(`${id}-data`).textContent.trim()));
      registry.viewers.push(new ReplayViewer(root, head, a));
      root.classList.add("ready");
    } catch (err) {
      fail(root, `The 3D replay could not be shown: ${err && err.message ? err.message : err}`);
    }
  }

  function hookCharts() {
    timeCharts().forEach((gd) => {
      if (gd.on) gd.on("plotly_hover", (ev) => { const x = ev.points && ev.points[0] && ev.points[0].x; if (typeof x === "number") registry.setTime(x); });
    });
  }

  window.addEventListener("load", () => {
    const roots = [...document.querySelectorAll("div.replay[data-replay]")];
    if (!window.THREE || !THREE.OrbitControls) { roots.forEach((r) => fail(r, "The 3D viewer's JavaScript (three.js) is missing from this page.")); return; }
    Promise.all(roots.map(start)).then(() => { registry.ready = true; hookCharts(); });
  });
})();
