// cutsim's viewer, part 1 of 4: vectors, column-major 4×4 matrices, quaternion slerp and the
// camera's axes. The page runs math.js, glb.js, viewer.js and tables.js as one script, in this
// order, inside one function scope (report/html/mod.rs joins them).

  const V = {
    sub: (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]],
    add: (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]],
    scale: (a, s) => [a[0] * s, a[1] * s, a[2] * s],
    cross: (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]],
    dot: (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2],
    norm: (a) => Math.hypot(a[0], a[1], a[2]),
    unit: (a) => V.scale(a, 1 / (V.norm(a) || 1)),
  };
  // Column-major 4×4 matrices, as WebGL takes them.
  const M = {
    mul(a, b) {
      const o = new Float32Array(16);
      for (let c = 0; c < 4; c++)
        for (let r = 0; r < 4; r++) {
          let s = 0;
          for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
          o[c * 4 + r] = s;
        }
      return o;
    },
    trs(t, q) {
      const [x, y, z, w] = q;
      return new Float32Array([
        1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0,
        2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0,
        2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0,
        t[0], t[1], t[2], 1,
      ]);
    },
    point(m, p) {
      return [0, 1, 2].map((r) => m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r]);
    },
    // A direction turned by m's rotation, and back (the transpose: m holds no scale).
    turn(m, v) {
      return [0, 1, 2].map((r) => m[r] * v[0] + m[4 + r] * v[1] + m[8 + r] * v[2]);
    },
    unturn(m, v) {
      return [0, 1, 2].map((c) => m[4 * c] * v[0] + m[4 * c + 1] * v[1] + m[4 * c + 2] * v[2]);
    },
    // The point whose image under m is p.
    unpoint(m, p) {
      return M.unturn(m, [p[0] - m[12], p[1] - m[13], p[2] - m[14]]);
    },
    perspective(fovy, aspect, near, far) {
      const f = 1 / Math.tan(fovy / 2), d = near - far;
      return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) / d, -1, 0, 0, (2 * far * near) / d, 0]);
    },
    lookAt(eye, target, up) {
      const z = V.unit(V.sub(eye, target)), x = V.unit(V.cross(up, z)), y = V.cross(z, x);
      return new Float32Array([x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0,
        -V.dot(x, eye), -V.dot(y, eye), -V.dot(z, eye), 1]);
    },
  };

  function slerp(a, b, f) {
    let d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    const s = d < 0 ? -1 : 1;
    d = Math.abs(d);
    if (d > 0.9995) {
      const q = a.map((v, i) => v + (s * b[i] - v) * f);
      const n = Math.hypot(...q);
      return q.map((v) => v / n);
    }
    const th = Math.acos(d), sa = Math.sin((1 - f) * th) / Math.sin(th), sb = (s * Math.sin(f * th)) / Math.sin(th);
    return a.map((v, i) => v * sa + b[i] * sb);
  }

  // The camera's axes looking from `view` (yaw about the vertical, pitch above the horizon): z
  // towards the eye, x to the right, y up on the screen.
  function viewAxes({ yaw, pitch }) {
    const z = [Math.cos(pitch) * Math.sin(yaw), Math.sin(pitch), Math.cos(pitch) * Math.cos(yaw)];
    const x = V.unit(V.cross([0, 1, 0], z));
    return { x, y: V.cross(z, x), z };
  }

  // The least and greatest of `points` along `axis`.
  function extent(points, axis) {
    let lo = Infinity, hi = -Infinity;
    for (const q of points) {
      const d = V.dot(q, axis);
      lo = Math.min(lo, d);
      hi = Math.max(hi, d);
    }
    return [lo, hi];
  }
