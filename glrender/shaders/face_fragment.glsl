in float l;
in float t;
in float eye_depth;
uniform sampler1D scale;
uniform int object;
void main() {
  int n = textureSize(scale, 0);
  vec4 c = texelFetch(scale, clamp(int(round((l + 1.0) * 0.5 * float(n - 1))), 0, n - 1), 0);
  if (t != 1.0) c.rgb = to_srgb(to_linear(c.rgb) * t);
  write(c, 0u, eye_depth, uint(object + 1));
}
