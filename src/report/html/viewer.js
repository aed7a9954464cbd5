// cutsim's viewer, part 3 of 4: draws the .glb scenes that report.html embeds, with WebGL 2 and
// nothing else. It reads only what cutsim writes: float positions, u32 indices, base colours, node
// translations and rotations, and LINEAR rotation channels. Triangles get flat normals from screen
// derivatives (the halves carry no normals). A view opens on the object: 30° off the cut plane, the
// halves pulled apart along its normal ("gap", for viewing only) so a cap shows, fitted to the
// halves, and carried with the positioner so the cut stays in view; "whole cell" frames the robot
// too. The camera orbits by dragging and zooms with the wheel; links fade where they come between
// the camera and the object, so they never hide it. The slider scrubs the motion; `?t=SECONDS` in
// the page's address starts it there, and `&paused` holds it.

  // The camera's vertical field of view, radians.
  const FIELD_OF_VIEW = 0.7;

  const VERTEX = `#version 300 es
  uniform mat4 uView, uProjection, uModel;
  in vec3 aPosition;
  out vec3 vWorld;
  void main() {
    vec4 world = uModel * vec4(aPosition, 1.0);
    vWorld = world.xyz;
    gl_Position = uProjection * uView * world;
    gl_PointSize = 7.0;
  }`;
  const FRAGMENT = `#version 300 es
  precision highp float;
  uniform vec4 uColour;
  uniform vec3 uEye;
  uniform bool uLit;
  uniform float uFade;
  in vec3 vWorld;
  out vec4 colour;
  void main() {
    vec3 c = uColour.rgb;
    float a = uColour.a;
    // See-through parts fade out nearer the camera than the object (uFade: its distance).
    if (a < 1.0 && uFade > 0.0) a *= clamp((distance(uEye, vWorld) - 0.6 * uFade) / (0.4 * uFade), 0.08, 1.0);
    if (uLit) {
      vec3 n = normalize(cross(dFdx(vWorld), dFdy(vWorld)));
      vec3 toEye = normalize(uEye - vWorld);
      float key = abs(dot(n, toEye));
      float sky = 0.5 + 0.5 * n.y;
      c *= 0.25 + 0.6 * key + 0.2 * sky;
    }
    colour = vec4(c, a);
  }`;

  function program(gl) {
    const compile = (type, text) => {
      const s = gl.createShader(type);
      gl.shaderSource(s, text);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      return s;
    };
    const p = gl.createProgram();
    gl.attachShader(p, compile(gl.VERTEX_SHADER, VERTEX));
    gl.attachShader(p, compile(gl.FRAGMENT_SHADER, FRAGMENT));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
    const u = (name) => gl.getUniformLocation(p, name);
    return { p, view: u("uView"), projection: u("uProjection"), model: u("uModel"), colour: u("uColour"), eye: u("uEye"), lit: u("uLit"), fade: u("uFade") };
  }

  class Viewer {
    // `state` carries time, play and camera over from a view that was stopped off screen.
    constructor(figure, bytes, state) {
      this.figure = figure;
      this.doc = parseGlb(bytes);
      this.canvas = figure.querySelector("canvas");
      const gl = (this.gl = this.canvas.getContext("webgl2", { antialias: true }));
      if (!gl) throw new Error("this browser has no WebGL 2");
      this.shader = program(gl);
      this.upload();
      this.animation();
      this.controls();
      this.frameCamera();
      // `report.html?t=4.5` starts every view 4.5 s into its motion (`&paused` holds it there).
      const query = new URLSearchParams(location.search);
      this.time = Math.min(Math.max(parseFloat(query.get("t")) || 0, 0), this.duration);
      this.playing = !query.has("paused");
      if (state) {
        const { gapValue, ...rest } = state;
        Object.assign(this, rest);
        this.gap.value = gapValue;
      }
      this.play.textContent = this.playing ? "pause" : "play";
      this.showFraming();
      this.last = null;
      requestAnimationFrame((t) => this.tick(t));
    }

    upload() {
      const gl = this.gl, doc = this.doc, json = doc.json;
      const buffers = new Map();
      const buffer = (index, target) => {
        if (!buffers.has(index)) {
          const b = gl.createBuffer();
          gl.bindBuffer(target, b);
          gl.bufferData(target, accessor(doc, index), gl.STATIC_DRAW);
          buffers.set(index, b);
        }
        return buffers.get(index);
      };
      const modes = [gl.POINTS, gl.LINES, gl.LINE_LOOP, gl.LINE_STRIP, gl.TRIANGLES];
      this.meshes = (json.meshes || []).map((mesh) =>
        mesh.primitives.map((prim) => {
          const vao = gl.createVertexArray();
          gl.bindVertexArray(vao);
          gl.bindBuffer(gl.ARRAY_BUFFER, buffer(prim.attributes.POSITION, gl.ARRAY_BUFFER));
          gl.enableVertexAttribArray(0);
          gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
          let count = json.accessors[prim.attributes.POSITION].count;
          if (prim.indices !== undefined) {
            gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, buffer(prim.indices, gl.ELEMENT_ARRAY_BUFFER));
            count = json.accessors[prim.indices].count;
          }
          gl.bindVertexArray(null);
          const material = json.materials[prim.material];
          const colour = material.pbrMetallicRoughness.baseColorFactor || [1, 1, 1, 1];
          return { vao, count, indexed: prim.indices !== undefined, mode: modes[prim.mode ?? 4], colour, name: material.name };
        })
      );
      const legend = this.figure.querySelector(".legend");
      if (legend) {
        // Points per material: the skipped targets' legend says how many of each reason.
        const points = new Map();
        for (const mesh of json.meshes || [])
          for (const prim of mesh.primitives)
            if (prim.mode === 0 && prim.indices !== undefined)
              points.set(prim.material, (points.get(prim.material) || 0) + json.accessors[prim.indices].count);
        const seen = new Set();
        json.materials.forEach((m, index) => {
          if (seen.has(m.name)) return;
          seen.add(m.name);
          const c = m.pbrMetallicRoughness.baseColorFactor.slice(0, 3).map((v) => Math.round(v * 255));
          const item = document.createElement("span");
          // The name comes from the file: text, never markup.
          const swatch = document.createElement("i");
          swatch.style.background = `rgb(${c.map((v) => (Number.isFinite(v) ? v : 0)).join(",")})`;
          const name = String(m.name ?? "");
          const skipped = name.match(/^skipped_(.+)$/);
          const label = skipped ? `skipped: ${skipped[1]} (${points.get(index) || 0})` : name.replace(/_/g, " ");
          item.append(swatch, label);
          legend.appendChild(item);
        });
      }
    }

    animation() {
      const json = this.doc.json;
      this.channels = new Map();
      this.duration = 0;
      const animation = (json.animations || [])[0];
      if (!animation) return;
      for (const c of animation.channels) {
        const s = animation.samplers[c.sampler];
        const times = accessor(this.doc, s.input), values = accessor(this.doc, s.output);
        this.channels.set(c.target.node, { times, values });
        this.duration = Math.max(this.duration, times[times.length - 1]);
      }
    }

    rotationAt(node, time) {
      const ch = this.channels.get(node);
      if (!ch) return this.doc.json.nodes[node].rotation || [0, 0, 0, 1];
      const t = ch.times, n = t.length, q = (i) => Array.from(ch.values.subarray(4 * i, 4 * i + 4));
      if (time <= t[0]) return q(0);
      if (time >= t[n - 1]) return q(n - 1);
      let lo = 0, hi = n - 1;
      while (hi - lo > 1) {
        const mid = (lo + hi) >> 1;
        if (t[mid] <= time) lo = mid;
        else hi = mid;
      }
      return slerp(q(lo), q(hi), (time - t[lo]) / (t[hi] - t[lo]));
    }

    // World matrix of every node at `time`.
    pose(time) {
      const json = this.doc.json, world = new Array(json.nodes.length);
      const visit = (i, parent) => {
        const node = json.nodes[i];
        world[i] = M.mul(parent, M.trs(node.translation || [0, 0, 0], this.rotationAt(i, time)));
        for (const c of node.children || []) visit(c, world[i]);
      };
      const identity = M.trs([0, 0, 0], [0, 0, 0, 1]);
      for (const r of json.scenes[json.scene || 0].nodes) visit(r, identity);
      return world;
    }

    // Each half's direction of travel for the gap: away from its cap, world frame at time 0.
    halfDirections(world) {
      const json = this.doc.json, out = new Map();
      json.nodes.forEach((node, i) => {
        if (node.mesh === undefined) return;
        json.meshes[node.mesh].primitives.forEach((prim) => {
          if (json.materials[prim.material].name !== "cut_face") return;
          const p = accessor(this.doc, prim.attributes.POSITION), idx = accessor(this.doc, prim.indices);
          let n = [0, 0, 0];
          for (let k = 0; k < idx.length; k += 3) {
            const v = [0, 1, 2].map((j) => M.point(world[i], [p[3 * idx[k + j]], p[3 * idx[k + j] + 1], p[3 * idx[k + j] + 2]]));
            n = V.add(n, V.cross(V.sub(v[1], v[0]), V.sub(v[2], v[0])));
          }
          out.set(i, V.scale(V.unit(n), -1));
        });
      });
      return out;
    }

    // The halves' box in the world frame at `time` (their gap aside), or null without halves.
    halvesBox(world) {
      const json = this.doc.json;
      let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
      for (const i of this.directions.keys()) {
        const a = json.accessors[json.meshes[json.nodes[i].mesh].primitives[0].attributes.POSITION];
        for (let k = 0; k < 8; k++) {
          const corner = [0, 1, 2].map((axis) => ((k >> axis) & 1 ? a.max : a.min)[axis]);
          const p = M.point(world[i], corner);
          lo = lo.map((v, j) => Math.min(v, p[j]));
          hi = hi.map((v, j) => Math.max(v, p[j]));
        }
      }
      return isFinite(lo[0]) ? { lo, hi, centre: V.scale(V.add(lo, hi), 0.5), size: V.norm(V.sub(hi, lo)) } : null;
    }

    // The halves' vertices in the world frame at `world`, each half moved by half of `gap` along
    // its direction.
    halfPoints(world, gap) {
      const json = this.doc.json, points = [];
      for (const [i, direction] of this.directions) {
        const p = accessor(this.doc, json.meshes[json.nodes[i].mesh].primitives[0].attributes.POSITION);
        const shift = V.scale(direction, gap / 2);
        for (let k = 0; k < p.length; k += 3) points.push(V.add(M.point(world[i], [p[k], p[k + 1], p[k + 2]]), shift));
      }
      return points;
    }

    // Where to look and from how far, looking from `view` (yaw, pitch), so that `points` are
    // centred in the view and each lies within `margin` of its edges.
    fitView(points, view, margin) {
      const { x, y, z } = viewAxes(view);
      const aspect = this.aspect(), tan = Math.tan(FIELD_OF_VIEW / 2);
      // As near as the edges allow, looking at `target`.
      const nearest = (target) => {
        let distance = 0;
        for (const q of points) {
          const r = V.sub(q, target), depth = V.dot(r, z);
          distance = Math.max(
            distance,
            depth + Math.abs(V.dot(r, x)) / (margin * tan * aspect),
            depth + Math.abs(V.dot(r, y)) / (margin * tan)
          );
        }
        return distance;
      };
      // Centred as seen from afar, then, a few times, moved by the middle of the points' extent
      // in perspective (the nearer half looks larger) and brought near again.
      const middle = (axis) => {
        const [lo, hi] = extent(points, axis);
        return (lo + hi) / 2;
      };
      let target = V.add(V.scale(x, middle(x)), V.add(V.scale(y, middle(y)), V.scale(z, middle(z))));
      for (let round = 0; round < 4; round++) {
        const distance = nearest(target);
        let [left, right, bottom, top] = [Infinity, -Infinity, Infinity, -Infinity];
        for (const q of points) {
          const r = V.sub(q, target), depth = distance - V.dot(r, z);
          const [u, v] = [V.dot(r, x) / depth, V.dot(r, y) / depth];
          [left, right, bottom, top] = [Math.min(left, u), Math.max(right, u), Math.min(bottom, v), Math.max(top, v)];
        }
        target = V.add(target, V.add(V.scale(x, ((left + right) / 2) * distance), V.scale(y, ((bottom + top) / 2) * distance)));
      }
      return { target, distance: nearest(target) };
    }

    aspect() {
      return this.canvas.clientWidth / this.canvas.clientHeight || 16 / 9;
    }

    // The object view. The camera looks from 30° off the cut plane, and the halves are apart by
    // 0.3 of their width across the normal, so about half of one cap shows past the other half.
    // Of the directions around the normal (every 30°, from either side of the plane, none from
    // under the floor) it takes the one in which the halves' outline best matches the view's
    // shape (a ring seen from above, not edge-on), the usual side when shapes tie; then it comes
    // as near as lets the halves span 90 % of the view's width or height.
    frameCamera() {
      const world = this.pose(0);
      this.directions = this.halfDirections(world);
      // The same in each half's own frame, so the gap turns with the positioner.
      this.localDirections = new Map(Array.from(this.directions, ([i, d]) => [i, M.unturn(world[i], d)]));
      const box = this.halvesBox(world);
      this.size = box ? box.size : 0.2;
      this.object = box ? box.centre : [0.3, 0.3, 0];
      this.cellView = { yaw: 0.3, pitch: 0.3, distance: Math.max(6 * this.size, 1.1) };
      this.framing = "cell";
      this.anchor = null;
      const dirs = Array.from(this.directions.values());
      if (!box || dirs.length !== 2) {
        Object.assign(this, (this.objectView = this.cellView));
        return;
      }
      // The cut's normal, from one half's cap towards the other.
      const n = V.unit(V.sub(dirs[0], dirs[1]));
      const extentOf = V.sub(box.hi, box.lo);
      const width = V.norm(V.sub(extentOf, V.scale(n, V.dot(extentOf, n))));
      this.gap.max = Math.max(0.06, 1.5 * this.size).toFixed(3);
      this.gap.step = (this.gap.max / 200).toFixed(4);
      this.gap.value = (0.3 * width).toFixed(4);
      const points = this.halfPoints(world, parseFloat(this.gap.value));
      const sample = points.filter((_, k) => k % Math.ceil(points.length / 4000) === 0);
      const u = V.unit(Math.abs(n[0]) < 0.9 ? V.cross(n, [1, 0, 0]) : V.cross(n, [0, 0, 1])), v = V.cross(n, u);
      const usual = viewAxes(this.cellView).z, aspect = this.aspect();
      let best = null;
      for (const side of [1, -1])
        for (let k = 0; k < 12; k++) {
          const along = V.add(V.scale(u, Math.cos((k * Math.PI) / 6)), V.scale(v, Math.sin((k * Math.PI) / 6)));
          const eye = V.add(V.scale(along, Math.cos(Math.PI / 6)), V.scale(n, side * Math.sin(Math.PI / 6)));
          if (eye[1] < -0.05) continue;
          const view = { yaw: Math.atan2(eye[0], eye[2]), pitch: Math.min(1.3, Math.asin(Math.min(1, eye[1]))) };
          const { x, y } = viewAxes(view);
          const [a, b] = [extent(sample, x), extent(sample, y)].map(([lo, hi]) => hi - lo);
          const shape = Math.min(a / aspect, b) / Math.max(a / aspect, b, 1e-12);
          const score = shape + 0.1 * V.dot(eye, usual);
          if (!best || score > best.score) best = { score, view };
        }
      const fitted = this.fitView(points, best.view, 0.9);
      // The object view moves with the halves as the positioner turns and tilts them: its target
      // and direction are held in the frame of the first half.
      this.anchor = { node: this.directions.keys().next().value, start: world };
      this.anchor.target = M.unpoint(world[this.anchor.node], fitted.target);
      this.objectView = { ...best.view, distance: fitted.distance };
      this.framing = "object";
      Object.assign(this, this.objectView);
    }

    // Where the camera looks from, and at, and which way is up on the screen: the object view as
    // fitted, carried with the halves; the cell view between the object and the shoulder.
    camera(world) {
      const axes = viewAxes(this);
      if (this.framing === "object" && this.anchor) {
        const now = world[this.anchor.node], then = this.anchor.start[this.anchor.node];
        const carried = (v) => M.turn(now, M.unturn(then, v));
        const target = M.point(now, this.anchor.target);
        return { target, eye: V.add(target, V.scale(carried(axes.z), this.distance)), up: carried([0, 1, 0]) };
      }
      const box = this.halvesBox(world), object = box ? box.centre : this.object;
      const target = V.add(object, V.scale(V.sub([0, 0.29, 0], object), 0.45));
      return { target, eye: V.add(target, V.scale(axes.z, this.distance)), up: [0, 1, 0] };
    }

    showFraming() {
      this.frameButton.textContent = this.framing === "object" ? "whole cell" : "object";
    }

    controls() {
      const f = this.figure;
      this.play = f.querySelector(".play");
      this.scrub = f.querySelector(".scrub");
      this.clock = f.querySelector(".clock");
      this.gap = f.querySelector(".gap");
      this.frameButton = f.querySelector(".frame");
      this.frameButton.addEventListener("click", () => {
        this.framing = this.framing === "object" ? "cell" : "object";
        Object.assign(this, this.framing === "object" ? this.objectView : this.cellView);
        this.showFraming();
      });
      this.scrub.max = this.duration;
      this.scrub.step = this.duration / 2000 || 0.001;
      this.play.addEventListener("click", () => {
        this.playing = !this.playing;
        this.play.textContent = this.playing ? "pause" : "play";
      });
      this.scrub.addEventListener("input", () => {
        this.time = parseFloat(this.scrub.value);
        this.playing = false;
        this.play.textContent = "play";
      });
      let drag = null;
      this.canvas.addEventListener("pointerdown", (e) => {
        drag = [e.clientX, e.clientY];
        this.canvas.setPointerCapture(e.pointerId);
      });
      this.canvas.addEventListener("pointerup", () => (drag = null));
      this.canvas.addEventListener("pointermove", (e) => {
        if (!drag) return;
        this.yaw -= (e.clientX - drag[0]) * 0.01;
        this.pitch = Math.max(-1.5, Math.min(1.5, this.pitch + (e.clientY - drag[1]) * 0.01));
        drag = [e.clientX, e.clientY];
      });
      this.canvas.addEventListener("wheel", (e) => {
        e.preventDefault();
        this.distance *= Math.exp(e.deltaY * 0.001);
      }, { passive: false });
    }

    // Frees the WebGL context (browsers keep only about 16) and the controls' listeners; returns
    // what a new view of this figure should continue from.
    stop() {
      this.stopped = true;
      const lose = this.gl.getExtension("WEBGL_lose_context");
      if (lose) lose.loseContext();
      this.canvas.replaceWith(this.canvas.cloneNode(false));
      const caption = this.figure.querySelector(".controls");
      caption.replaceWith(caption.cloneNode(true));
      this.figure.querySelector(".legend").textContent = "";
      const { time, playing, yaw, pitch, distance, framing } = this;
      return { time, playing, yaw, pitch, distance, framing, gapValue: this.gap.value };
    }

    tick(now) {
      if (this.stopped) return;
      if (this.last !== null && this.playing && this.duration > 0) {
        this.time = (this.time + (now - this.last) / 1000) % this.duration;
      }
      // In every state: a view opened at `?t=3&paused` shows its slider at 3 s.
      this.scrub.value = this.time;
      this.last = now;
      this.clock.textContent = `${this.time.toFixed(2)} / ${this.duration.toFixed(2)} s`;
      this.draw();
      requestAnimationFrame((t) => this.tick(t));
    }

    draw() {
      const gl = this.gl, s = this.shader, json = this.doc.json, canvas = this.canvas;
      const width = canvas.clientWidth * devicePixelRatio, height = canvas.clientHeight * devicePixelRatio;
      if (canvas.width !== width || canvas.height !== height) [canvas.width, canvas.height] = [width, height];
      gl.viewport(0, 0, canvas.width, canvas.height);
      gl.clearColor(0.97, 0.97, 0.96, 1);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      gl.enable(gl.DEPTH_TEST);
      gl.useProgram(s.p);
      const world = this.pose(this.time), gap = parseFloat(this.gap.value) / 2;
      const { target, eye, up } = this.camera(world);
      gl.uniformMatrix4fv(s.view, false, M.lookAt(eye, target, up));
      const near = Math.max(1e-3, Math.min(0.01, this.distance / 50));
      gl.uniformMatrix4fv(s.projection, false, M.perspective(FIELD_OF_VIEW, canvas.width / canvas.height, near, 20));
      gl.uniform3fv(s.eye, eye);
      gl.uniform1f(s.fade, this.distance);
      const items = [];
      json.nodes.forEach((node, i) => {
        if (node.mesh === undefined) return;
        let model = world[i];
        const d = this.localDirections.get(i);
        if (d && gap > 0) model = M.mul(model, M.trs(V.scale(d, gap), [0, 0, 0, 1]));
        for (const prim of this.meshes[node.mesh]) items.push({ model, prim });
      });
      // Opaque first, then the see-through links without writing depth.
      items.sort((a, b) => (a.prim.colour[3] < 1) - (b.prim.colour[3] < 1));
      for (const { model, prim } of items) {
        const blend = prim.colour[3] < 1;
        if (blend) {
          gl.enable(gl.BLEND);
          gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
          gl.depthMask(false);
        }
        gl.uniformMatrix4fv(s.model, false, model);
        gl.uniform4fv(s.colour, prim.colour);
        gl.uniform1i(s.lit, prim.mode === gl.TRIANGLES ? 1 : 0);
        gl.bindVertexArray(prim.vao);
        if (prim.indexed) gl.drawElements(prim.mode, prim.count, gl.UNSIGNED_INT, 0);
        else gl.drawArrays(prim.mode, 0, prim.count);
        if (blend) {
          gl.disable(gl.BLEND);
          gl.depthMask(true);
        }
      }
      gl.bindVertexArray(null);
    }
  }

  // A view runs only while its figure is on (or near) the screen: a report of many objects would
  // otherwise ask for more WebGL contexts than a browser keeps alive.
  const views = new Map();
  const observer = new IntersectionObserver((entries) => {
    for (const entry of entries) {
      const figure = entry.target, view = views.get(figure);
      if (entry.isIntersecting && !view?.viewer) {
        try {
          const bytes = view?.bytes ?? decode(document.getElementById(figure.dataset.glb).textContent.trim());
          views.set(figure, { bytes, viewer: new Viewer(figure, bytes, view?.state) });
        } catch (e) {
          figure.querySelector(".clock").textContent = `cannot show this scene: ${e.message}`;
          console.error(e);
        }
      } else if (!entry.isIntersecting && view?.viewer) {
        views.set(figure, { bytes: view.bytes, state: view.viewer.stop() });
      }
    }
  }, { rootMargin: "300px" });
  for (const figure of document.querySelectorAll("figure.scene")) observer.observe(figure);
