sample in vec2 local;  // per sample: the disk's edge is anti-aliased by the multisampling
sample in float eye_depth;
flat in vec4 tint;
flat in uint id;
flat in uint pass_index;
void main() {
  if (dot(local, local) > 1.0) discard;
  write(tint, pass_index, eye_depth, id);
}
