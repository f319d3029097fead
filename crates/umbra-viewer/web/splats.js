// The page's splats: every point is one GL point (a screen-aligned square), and for disks and
// facets the fragment shader casts the pixel's ray at the point's plane, as the PNG renderer
// does (src/raster.rs): a pixel is covered when the ray meets the plane within the radius (a
// disk) or inside the square of the disk's area (a facet), at that depth (gl_FragDepth).
// A disk whose bounding sphere spans less than a pixel is one pixel. One vertex per point, with
// no instancing: software WebGL (SwiftShader) draws each instance of an instanced draw as a
// draw of its own, which made a frame of 200,000 instanced disks take seconds.
import * as THREE from 'three';

export const uniforms = {
  mode: { value: 1 }, pointSize: { value: 2 }, viewport: { value: new THREE.Vector2(1, 1) },
  proj: { value: new THREE.Vector4(1, 1, -1, 0) }, maxSize: { value: 64 },
  cropLo: { value: new THREE.Vector3(-1e30, -1e30, -1e30) },
  cropHi: { value: new THREE.Vector3(1e30, 1e30, 1e30) }, shade: { value: 0 },
};

// Sets the uniforms that follow the camera and the canvas.
export function updateUniforms(camera, width, height, maxPointSize) {
  const e = camera.projectionMatrix.elements;
  uniforms.proj.value.set(e[0], e[5], e[10], e[14]);
  uniforms.viewport.value.set(width, height);
  uniforms.maxSize.value = maxPointSize;
}

export const material = new THREE.ShaderMaterial({
  uniforms,
  vertexShader: `
    attribute vec3 inrm; attribute float irad; attribute vec3 icol;
    uniform float mode; uniform float pointSize; uniform vec2 viewport; uniform float shade;
    uniform vec3 cropLo; uniform vec3 cropHi; uniform float maxSize;
    varying vec3 vcol; varying vec3 vc; varying vec3 vn; varying vec3 va; varying vec3 vb;
    varying float vr; varying float vkind;
    void main() {
      vcol = icol; vkind = 0.0; vc = vec3(0.0); vn = vec3(0.0); va = vec3(0.0); vb = vec3(0.0); vr = 0.0;
      if (any(lessThan(position, cropLo)) || any(greaterThan(position, cropHi))) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0); gl_PointSize = 1.0; return;
      }
      vec4 wc = modelMatrix * vec4(position, 1.0);
      vec4 ec = viewMatrix * wc;
      gl_Position = projectionMatrix * ec;
      gl_PointSize = pointSize;
      if (mode < 0.5 || !(irad > 0.0)) return;
      vec3 n = inrm; float l = length(n);
      vec3 nw = mat3(modelMatrix) * n;
      if (l > 0.0) { n /= l; nw = normalize(nw); }
      else { nw = normalize(cameraPosition - wc.xyz); n = mat3(modelMatrix) * nw; }
      if (shade > 0.5) vcol *= 0.3 + 0.7 * abs(dot(nw, normalize(wc.xyz - cameraPosition)));
      // The tangent frame of the file's normal (Duff et al. 2017), as the PNG renderer has it.
      float s = n.z >= 0.0 ? 1.0 : -1.0;
      float a = -1.0 / (s + n.z);
      float b = n.x * n.y * a;
      vec3 t1 = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
      vec3 t2 = vec3(b, s + n.y * n.y * a, -n.y);
      float h = mode < 1.5 ? irad : irad * 0.886226925;
      float bound = mode < 1.5 ? h : h * 1.41421356;
      float d = -ec.z;
      float f = projectionMatrix[1][1] * viewport.y * 0.5;
      if (2.0 * bound * f < d) { gl_PointSize = 1.0; return; }
      vkind = 1.0;
      vc = ec.xyz; vn = mat3(viewMatrix) * nw; vr = h;
      va = mat3(modelViewMatrix) * t1; vb = mat3(modelViewMatrix) * t2;
      float size = d > bound ? 2.0 * bound * f / (d - bound) * (1.0 + bound / d) + 2.0 : maxSize;
      gl_PointSize = min(ceil(size), maxSize);
    }`,
  fragmentShader: `
    uniform float mode; uniform vec2 viewport; uniform vec4 proj;
    varying vec3 vcol; varying vec3 vc; varying vec3 vn; varying vec3 va; varying vec3 vb;
    varying float vr; varying float vkind;
    void main() {
      if (vkind < 0.5) { gl_FragDepth = gl_FragCoord.z; gl_FragColor = vec4(vcol, 1.0); return; }
      vec2 ndc = gl_FragCoord.xy / viewport * 2.0 - 1.0;
      vec3 d = vec3(ndc.x / proj.x, ndc.y / proj.y, -1.0);
      float dn = dot(d, vn);
      if (abs(dn) < 1e-12) discard;
      float t = dot(vc, vn) / dn;
      if (t <= 0.0) discard;
      vec3 q = t * d - vc;
      if (mode < 1.5) { if (dot(q, q) > vr * vr) discard; }
      else if (abs(dot(q, va)) > vr || abs(dot(q, vb)) > vr) discard;
      gl_FragDepth = 0.5 + 0.5 * (proj.z * -t + proj.w) / t;
      gl_FragColor = vec4(vcol, 1.0);
    }`,
});

// The GL points of one node: positions, normals, radii and colours.
export function splats(node, col) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(node.pos, 3));
  g.setAttribute('inrm', new THREE.BufferAttribute(node.nrm, 3));
  g.setAttribute('irad', new THREE.BufferAttribute(node.rad, 1));
  g.setAttribute('icol', new THREE.BufferAttribute(col, 3));
  const pts = new THREE.Points(g, material);
  pts.frustumCulled = false;
  return pts;
}
