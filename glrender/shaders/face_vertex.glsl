#version 450 core
invariant gl_Position;
layout(location = 0) in vec3 position;
layout(location = 1) in float diffuse;
layout(location = 2) in float tone;
uniform mat4 view_proj;
uniform mat4 view;
out float l;
out float t;
out float eye_depth;
void main() {
  l = diffuse;
  t = tone;
  eye_depth = -(view * vec4(position, 1.0)).z;
  gl_Position = view_proj * vec4(position, 1.0);
}
