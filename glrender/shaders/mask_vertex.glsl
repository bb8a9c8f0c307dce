#version 450 core
invariant gl_Position;
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
uniform mat4 view_proj;
uniform vec3 eye;
uniform vec3 forward;
uniform bool perspective;
out float facing;
void main() {
  facing = dot(normal, perspective ? normalize(position - eye) : forward);
  gl_Position = view_proj * vec4(position, 1.0);
}
