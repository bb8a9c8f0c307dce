invariant gl_Position;
uniform mat4 view_proj;
uniform mat4 view;
// Halftone disks: each corner moved `bias` mm toward the eye along its ray (DiskParams::
// halftone_bias), from `eye` (perspective) or against `forward`.
uniform float bias;
uniform vec3 eye;
uniform vec3 forward;
uniform int perspective;
sample out vec2 local;
sample out float eye_depth;
flat out vec4 tint;
flat out uint id;
flat out uint pass_index;
void main() {
  // A triangle in the disk's own plane, the one circumscribed about it: the rasteriser gives
  // every sample the plane's exact depth. One triangle, not a quad of two: at a disk's few
  // pixels llvmpipe's cost goes by the triangle (occluder pass at 1M disks 1025 -> 575 ms).
  const vec2 kCorners[3] = vec2[3](vec2(0.0, 2.0), vec2(-1.7320508, -1.0), vec2(1.7320508, -1.0));
  vec2 c = kCorners[gl_VertexID];
  vec3 n = normalize(disk_normal());
  vec3 centre = disk_centre();
  float r = disk_radius();
  if (unmade == 2) {  // a halftone dot: round, facing the eye (illustrate's halftone_dot())
    vec3 ray = perspective != 0 ? normalize(centre - eye) : forward;
    float cn = min(1.0, abs(dot(n, ray)));
    float tan_tilt = sqrt(max(0.0, 1.0 - cn * cn)) / max(cn, 1e-9);
    r *= sqrt(cn);
    centre -= ray * (r * min(tan_tilt, 3.0));
    n = -ray;
  }
  vec3 a = normalize(abs(n.x) < 0.9 ? cross(n, vec3(1, 0, 0)) : cross(n, vec3(0, 1, 0)));
  vec3 b = cross(n, a);
  local = c;
  tint = disk_colour();
  id = uint(object + 1);
  pass_index = pass;
  vec3 corner = centre + r * (c.x * a + c.y * b);
  if (bias != 0.0) corner -= bias * (perspective != 0 ? normalize(corner - eye) : forward);
  eye_depth = -(view * vec4(corner, 1.0)).z;
  gl_Position = view_proj * vec4(corner, 1.0);  // invariant: the same depth in both passes
}
