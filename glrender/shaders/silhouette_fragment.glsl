noperspective in vec2 local;
noperspective in vec3 ray;
flat in vec2 axes;
flat in vec2 centre_px;
flat in vec2 axis1;
flat in float half_width;
flat in vec3 c_eye;
flat in vec3 n_eye;
flat in float rad;
flat in vec4 tint;
flat in uint id;
flat in uint pass_index;
uniform mat4 proj;
uniform vec2 viewport;
uniform int perspective;
uniform int samples;  // the framebuffer's, at most 16
uniform vec2 sample_offsets[16];  // their positions, from the pixel's centre
// Distance from p (first quadrant) to the ellipse of semi-axes a >= b, zero inside, and the
// ellipse's point nearest p: a few steps of the curvature-based iteration, and a segment where
// the ellipse is too thin to iterate on.
float ellipse_distance(vec2 p, float a, float b, out vec2 nearest) {
  nearest = p;
  if (b < 0.05) {
    nearest = vec2(min(p.x, a), 0.0);
    return length(vec2(max(p.x - a, 0.0), p.y));
  }
  if ((p.x * p.x) / (a * a) + (p.y * p.y) / (b * b) <= 1.0) return 0.0;
  float tx = 0.70710678, ty = 0.70710678;
  for (int i = 0; i < 4; ++i) {
    vec2 e = vec2((a * a - b * b) * tx * tx * tx / a, (b * b - a * a) * ty * ty * ty / b);
    vec2 r = vec2(a * tx, b * ty) - e, q = p - e;
    vec2 t = clamp((q * (length(r) / length(q)) + e) / vec2(a, b), 0.0, 1.0);
    t /= length(t);
    tx = t.x;
    ty = t.y;
  }
  nearest = vec2(a * tx, b * ty);
  return distance(p, nearest);
}

// Where the eye ray through pixel position px meets the disk's plane (eye space); false when
// the ray runs along the plane.
bool on_plane(vec2 px, vec3 c, vec3 n, out vec3 q) {
  vec2 ndc = px / viewport * 2.0 - 1.0;
  vec3 o = vec3(0.0), d = vec3(0.0, 0.0, -1.0);
  if (perspective != 0)
    d = vec3((ndc.x + proj[2][0]) / proj[0][0], (ndc.y + proj[2][1]) / proj[1][1], -1.0);
  else
    o = vec3((ndc.x - proj[3][0]) / proj[0][0], (ndc.y - proj[3][1]) / proj[1][1], 0.0);
  float den = dot(n, d);
  if (abs(den) <= 1e-6 * length(d)) return false;
  q = o + d * (dot(n, c - o) / den);
  return true;
}

void main() {
  // A pen of the line's width traced round the disk's exact footprint. Shaded once a pixel
  // (the 1M-point frame 1.86 -> 1.24 s on llvmpipe), which covers the samples within the pen:
  // the signed distance at each is the centre's plus the step along its gradient. Outside the ellipse
  // that is the exact distance's; inside, the implicit function's first-order distance.
  vec2 nearest;
  float dist = ellipse_distance(abs(local), axes.x, axes.y, nearest);
  if (dist > half_width + 0.75) discard;
  vec2 g = local / max(axes * axes, vec2(1e-12));  // half the gradient of (x/a)^2 + (y/b)^2 - 1
  float lq = length(g);
  vec2 gradient = dist > 0.0 ? sign(local) * (abs(local) - nearest) / dist
                  : lq > 1e-6 ? g / lq : vec2(0.0);
  float base = dist > 0.0 ? dist : lq > 1e-6 ? 0.5 * (dot(local, g) - 1.0) / lq : -1e6;
  int mask = 0;
  for (int s = 0; s < samples; ++s) {
    vec2 step = vec2(dot(sample_offsets[s], axis1), dot(sample_offsets[s], vec2(-axis1.y, axis1.x)));
    if (base + dot(gradient, step) <= half_width) mask |= 1 << s;
  }
  if (mask == 0) discard;
  gl_SampleMask[0] = mask;
  vec3 o = perspective != 0 ? vec3(0.0) : ray;
  vec3 d = perspective != 0 ? ray : vec3(0.0, 0.0, -1.0);
  float den = dot(n_eye, d);
  vec3 q;
  bool hit = false;
  if (abs(den) > 1e-6 * length(d)) {
    q = o + d * (dot(n_eye, c_eye - o) / den);
    hit = distance(q, c_eye) <= rad;
  }
  if (!hit) {
    // The widening: the depth of the rim point the pen is on, as a tube round the rim would
    // have, so the pen hides where the rim hides. Where the ellipse is thinner than the pen,
    // the pen covers the near and the far side of the rim at once and takes the depth of the
    // disk's point nearest the eye.
    vec2 rim = centre_px + sign(local.x) * nearest.x * axis1 +
               sign(local.y) * nearest.y * vec2(-axis1.y, axis1.x);
    if (axes.y < half_width || !on_plane(rim, c_eye, n_eye, q)) {
      vec3 toward = perspective != 0 ? -normalize(c_eye) : vec3(0.0, 0.0, 1.0);
      vec3 t = toward - n_eye * dot(n_eye, toward);
      float l = length(t);
      q = l > 1e-6 ? c_eye + t * (rad / l) : c_eye;
    } else {
      vec3 r = q - c_eye;
      float l = length(r);
      if (l > rad) q = c_eye + r * (rad / l);
    }
  }
  vec4 cq = proj * vec4(q, 1.0);
  gl_FragDepth = clamp(0.5 + 0.5 * cq.z / cq.w, 0.0, 1.0);
  write(tint, pass_index, -q.z, id);
}
