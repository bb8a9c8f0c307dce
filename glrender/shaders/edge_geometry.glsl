#version 450 core
layout(triangles_adjacency) in;
layout(triangle_strip, max_vertices = 12) out;
in float v_depth[];
noperspective out float eye_depth;
uniform vec2 viewport;
uniform float half_width;
vec3 s[6];
void corner(vec2 px, float z, float depth) {
  gl_Position = vec4(px / viewport * 2.0 - 1.0, z, 1.0);
  eye_depth = depth;
  EmitVertex();
}
// Twice the signed area on screen: positive counter-clockwise, facing the viewer.
float area(int a, int b, int c) {
  return (s[b].x - s[a].x) * (s[c].y - s[a].y) - (s[b].y - s[a].y) * (s[c].x - s[a].x);
}
void main() {
  for (int i = 0; i < 6; ++i) {
    vec4 c = gl_in[i].gl_Position;
    if (c.w <= 0.0) return;
    s[i] = vec3((c.xy / c.w * 0.5 + 0.5) * viewport, c.z / c.w);
  }
  // Vertices 0, 2, 4 are the triangle, 1, 3, 5 the vertices across its edges. The front faces
  // were the first pass's; of a back face, only the edges toward a front face can be on the
  // outline (the others lie behind the front faces), and those are drawn. A boundary edge has
  // the triangle's own third vertex across it and is drawn whichever way the face looks.
  bool back = area(0, 2, 4) <= 0.0;
  for (int e = 0; e < 3; ++e) {
    int i = 2 * e, j = (2 * e + 2) % 6, across = 2 * e + 1, third = (2 * e + 4) % 6;
    bool boundary = gl_in[across].gl_Position == gl_in[third].gl_Position;
    if (!boundary && !(back && area(j, i, across) > 0.0)) continue;
    vec2 d = s[j].xy - s[i].xy;
    float len = length(d);
    d = len > 1e-6 ? d / len : vec2(1.0, 0.0);
    vec2 n = vec2(-d.y, d.x) * half_width;
    vec2 a = s[i].xy - d * half_width, b = s[j].xy + d * half_width;
    corner(a + n, s[i].z, v_depth[i]);
    corner(a - n, s[i].z, v_depth[i]);
    corner(b + n, s[j].z, v_depth[j]);
    corner(b - n, s[j].z, v_depth[j]);
    EndPrimitive();
  }
}
