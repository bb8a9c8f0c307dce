#version 450 core
invariant gl_Position;
layout(location = 0) in vec3 position;
uniform mat4 view_proj;
uniform mat4 view;
out float v_depth;
void main() {
  v_depth = -(view * vec4(position, 1.0)).z;
  gl_Position = view_proj * vec4(position, 1.0);
}
