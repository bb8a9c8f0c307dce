uint own() { return point - first_point; }
vec3 disk_normal() {
  if (unmade == 0) return normal;
  uint i = 3u * own();
  return vec3(point_normal[i], point_normal[i + 1u], point_normal[i + 2u]);
}
vec3 disk_centre() {
  if (unmade == 0) return centre;
  uint i = 3u * own();
  return vec3(point_position[i], point_position[i + 1u], point_position[i + 2u]) +
         shift * disk_normal();
}
float disk_radius() { return unmade == 2 ? point_radius[own()] : radius; }
vec4 disk_colour() {
  if (shade == 0) return colour;
  float l = dot(disk_normal(), light);
  vec4 c;
  if (shade == 2) {  // 1 + Shading::standard
    c = vec4(to_srgb(diffuse * (ambient + (1.0 - ambient) * clamp(l, 0.0, 1.0))), alpha);
  } else {  // an entry of the scale: flat's one (1), cool-to-warm's (3) or discrete's (4)
    int n = textureSize(scale, 0);
    float t = shade == 4 ? clamp(l, 0.0, 1.0) : clamp(0.5 * (1.0 + l), 0.0, 1.0);
    c = texelFetch(scale, shade == 1 ? 0 : min(n - 1, int(floor(t * float(n)))), 0);
  }
  float tone = toned != 0 ? point_tone[own()] : 1.0;
  if (tone != 1.0) c.rgb = to_srgb(to_linear(c.rgb) * tone);
  return c;
}
