uniform mat4 view;
uniform mat4 proj;
uniform vec2 viewport;
uniform float width;
uniform int perspective;
noperspective out vec2 local;  // pixels along the ellipse's axes
noperspective out vec3 ray;
flat out vec2 axes;  // the ellipse's semi-axes in pixels
flat out vec2 centre_px;  // the ellipse's centre in pixels
flat out vec2 axis1;      // its major axis on screen (unit)
flat out float half_width;
flat out vec3 c_eye;
flat out vec3 n_eye;
flat out float rad;
flat out vec4 tint;
flat out uint id;
flat out uint pass_index;
vec2 to_pixels(vec3 e) {
  vec4 c = proj * vec4(e, 1.0);
  return (c.xy / c.w * 0.5 + 0.5) * viewport;
}
void main() {
  vec2 corner = vec2((gl_VertexID & 1) == 0 ? -1.0 : 1.0, (gl_VertexID & 2) == 0 ? -1.0 : 1.0);
  vec3 n = normalize(disk_normal());
  float disk_r = disk_radius();
  vec3 a = normalize(abs(n.x) < 0.9 ? cross(n, vec3(1, 0, 0)) : cross(n, vec3(0, 1, 0)));
  vec3 b = cross(n, a);
  c_eye = (view * vec4(disk_centre(), 1.0)).xyz;
  n_eye = normalize(mat3(view) * n);
  rad = disk_r;
  tint = disk_colour();
  id = uint(object + 1);
  pass_index = pass;
  vec3 ae = mat3(view) * a * disk_r, be = mat3(view) * b * disk_r;
  vec2 pc = to_pixels(c_eye);
  vec2 ja = 0.5 * (to_pixels(c_eye + ae) - to_pixels(c_eye - ae));
  vec2 jb = 0.5 * (to_pixels(c_eye + be) - to_pixels(c_eye - be));
  // The ellipse's principal axes on screen, in pixels.
  float sxx = ja.x * ja.x + jb.x * jb.x, sxy = ja.x * ja.y + jb.x * jb.y,
        syy = ja.y * ja.y + jb.y * jb.y;
  float mid = 0.5 * (sxx + syy), disc = sqrt(max(mid * mid - (sxx * syy - sxy * sxy), 0.0));
  float l1 = mid + disc, l2 = max(mid - disc, 0.0);
  vec2 e1 = abs(sxy) > 1e-9 * l1 ? normalize(vec2(l1 - syy, sxy))
                                 : (sxx >= syy ? vec2(1.0, 0.0) : vec2(0.0, 1.0));
  vec2 e2 = vec2(-e1.y, e1.x);
  axes = vec2(sqrt(l1), sqrt(l2));
  centre_px = pc;
  axis1 = e1;
  half_width = 0.5 * width;
  local = corner * (axes + half_width);
  vec2 px = pc + local.x * e1 + local.y * e2;
  vec2 ndc = px / viewport * 2.0 - 1.0;
  if (perspective != 0)
    ray = vec3((ndc.x + proj[2][0]) / proj[0][0], (ndc.y + proj[2][1]) / proj[1][1], -1.0);
  else
    ray = vec3((ndc.x - proj[3][0]) / proj[0][0], (ndc.y - proj[3][1]) / proj[1][1], 0.0);
  vec4 cc = proj * vec4(c_eye, 1.0);
  gl_Position = vec4(ndc, cc.z / cc.w, 1.0);
}
